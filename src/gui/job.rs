//! One background computation at a time for a panel (jerk sweep, envelope, auto-tune, loop
//! analysis): the engine call runs on its own thread, the window keeps drawing the last result
//! and polls for the new one every frame.
//!
//! A [`Job`] holds at most one running computation. Starting another cancels the first (through
//! its [`Progress::cancel`] flag, for the engine calls that look at one) and forgets its result.
//! The worker wakes the window when it is done. This module runs engine calls; it computes
//! nothing itself.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, TryRecvError};
use std::time::{Duration, Instant};

/// What a running computation shares with the window.
#[derive(Debug, Default)]
pub struct Progress {
    /// Units of work done so far (simulations, for the auto-tuner).
    pub done: AtomicUsize,
    /// Units of work in all, when known (0: unknown).
    pub total: AtomicUsize,
    /// Set by the window to ask the computation to stop.
    pub cancel: AtomicBool,
}

impl Progress {
    /// Records `done` units of work.
    pub fn set(&self, done: usize) {
        self.done.store(done, Ordering::Relaxed);
    }

    /// Records `done` of `total` units of work.
    pub fn set_of(&self, done: usize, total: usize) {
        self.total.store(total, Ordering::Relaxed);
        self.done.fetch_max(done, Ordering::Relaxed);
    }
}

struct Running<T> {
    rx: Receiver<T>,
    progress: Arc<Progress>,
    started: Instant,
}

/// At most one background computation producing a `T`.
pub struct Job<T> {
    running: Option<Running<T>>,
}

impl<T> Default for Job<T> {
    fn default() -> Self {
        Self { running: None }
    }
}

impl<T> std::fmt::Debug for Job<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job")
            .field("running", &self.running.is_some())
            .finish()
    }
}

/// How a poll found the computation.
#[derive(Debug)]
pub enum Poll<T> {
    /// Nothing is running, or it has not finished.
    Pending,
    /// It finished with this result.
    Done(T),
    /// Its thread stopped without a result (a defect in the engine call).
    Failed,
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` on a new thread, cancelling (and forgetting) any computation still running;
    /// `ctx` is woken when it is done.
    ///
    /// # Errors
    /// When no thread can be started.
    pub fn start(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce(&Progress) -> T + Send + 'static,
    ) -> Result<(), String> {
        self.cancel();
        let (tx, rx) = mpsc::channel();
        let progress = Arc::new(Progress::default());
        let shared = Arc::clone(&progress);
        let ctx = ctx.clone();
        std::thread::Builder::new()
            .name("pfc-analysis".to_owned())
            .spawn(move || {
                let out = work(&shared);
                let _ = tx.send(out);
                ctx.request_repaint();
            })
            .map_err(|e| format!("could not start a worker thread: {e}"))?;
        self.running = Some(Running {
            rx,
            progress,
            started: Instant::now(),
        });
        Ok(())
    }

    /// Asks the running computation to stop and forgets it.
    pub fn cancel(&mut self) {
        if let Some(r) = self.running.take() {
            r.progress.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Asks the running computation to stop but keeps waiting for its (partial) result.
    pub fn request_cancel(&self) {
        if let Some(r) = &self.running {
            r.progress.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Whether a computation is running.
    #[must_use]
    pub fn is_running(&self) -> bool {
        self.running.is_some()
    }

    /// Whether the running computation was asked to stop.
    #[must_use]
    pub fn is_cancelling(&self) -> bool {
        self.running
            .as_ref()
            .is_some_and(|r| r.progress.cancel.load(Ordering::Relaxed))
    }

    /// Work done by the running computation, and how long it has run.
    #[must_use]
    pub fn progress(&self) -> Option<(usize, Duration)> {
        self.running
            .as_ref()
            .map(|r| (r.progress.done.load(Ordering::Relaxed), r.started.elapsed()))
    }

    /// The units of work in all, when the running computation knows them.
    #[must_use]
    pub fn total(&self) -> Option<usize> {
        let r = self.running.as_ref()?;
        let total = r.progress.total.load(Ordering::Relaxed);
        (total > 0).then_some(total)
    }

    /// The fraction of the work done, when the computation knows its total.
    #[must_use]
    pub fn fraction(&self) -> Option<f32> {
        let r = self.running.as_ref()?;
        let total = r.progress.total.load(Ordering::Relaxed);
        (total > 0).then(|| r.progress.done.load(Ordering::Relaxed) as f32 / total as f32)
    }

    /// Takes the result if the computation has finished, without waiting.
    pub fn poll(&mut self) -> Poll<T> {
        let Some(r) = &self.running else {
            return Poll::Pending;
        };
        let received = match r.rx.try_recv() {
            Ok(out) => Some(Some(out)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(None),
        };
        self.settle(received)
    }

    /// Waits up to `timeout` for the running computation (tests and headless use).
    pub fn wait(&mut self, timeout: Duration) -> Poll<T> {
        let Some(r) = &self.running else {
            return Poll::Pending;
        };
        let received = match r.rx.recv_timeout(timeout) {
            Ok(out) => Some(Some(out)),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => Some(None),
        };
        self.settle(received)
    }

    /// `None`: still running; `Some(None)`: the thread ended without a result.
    fn settle(&mut self, received: Option<Option<T>>) -> Poll<T> {
        let Some(out) = received else {
            return Poll::Pending;
        };
        self.running = None;
        out.map_or(Poll::Failed, Poll::Done)
    }
}

/// A [`Job`] with the last result it delivered and the last error, as each tab holds one.
#[derive(Debug)]
pub struct Worker<T> {
    /// The computation, if one is running.
    pub job: Job<T>,
    /// The last finished result, shown until the next one arrives.
    pub result: Option<T>,
    /// Why the last request could not run or finish.
    pub error: Option<String>,
}

impl<T> Default for Worker<T> {
    fn default() -> Self {
        Self {
            job: Job::default(),
            result: None,
            error: None,
        }
    }
}

impl<T: Send + 'static> Worker<T> {
    /// Starts `work`, as [`Job::start`]; a thread that cannot start becomes the error.
    pub fn start(
        &mut self,
        ctx: &egui::Context,
        work: impl FnOnce(&Progress) -> T + Send + 'static,
    ) {
        self.error = self.job.start(ctx, work).err();
    }

    fn take(&mut self, poll: Poll<T>) {
        match poll {
            Poll::Pending => {}
            Poll::Done(out) => {
                self.error = None;
                self.result = Some(out);
            }
            Poll::Failed => {
                self.error = Some(
                    "the computation stopped without a result (a defect in the engine call)"
                        .to_owned(),
                );
            }
        }
    }
}

/// What the workbench does with each of its background computations every frame, whatever
/// their result: take a finished one, or wait for it (tests and headless use).
pub(super) trait Background {
    /// Takes a finished result, without waiting.
    fn poll(&mut self);

    /// Waits up to `timeout` for the running computation, and takes its result.
    fn wait(&mut self, timeout: Duration);
}

impl<T: Send + 'static> Background for Worker<T> {
    fn poll(&mut self) {
        let poll = self.job.poll();
        self.take(poll);
    }

    fn wait(&mut self, timeout: Duration) {
        let poll = self.job.wait(timeout);
        self.take(poll);
    }
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        if let Some(r) = &self.running {
            r.progress.cancel.store(true, Ordering::Relaxed);
        }
    }
}

/// "3.2 s" or "450 ms", for progress lines.
#[must_use]
pub(super) fn fmt_elapsed(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1.0 {
        format!("{:.0} ms", s * 1e3)
    } else {
        format!("{s:.1} s")
    }
}
