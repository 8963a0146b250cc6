//! The proof that a generated C module is the engine's law, shared by the `codegen*` test files
//! (included by path beside `strict_cc.rs`, as [`crate::strict_cc`]): a scenario's modules
//! compiled with a driver program under the strictest C99, whose planner is compared with the
//! engine's reference signals, which replays the inputs the engine's own law was given in its
//! closed-loop run (the measured motor position, encoder rounding and noise included), and which
//! closes the loop around the engine's plant in lockstep, its currents and metrics compared with
//! the run `simulate` gives.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

use pfc_workbench::engine::control::law::{ControlLaw, LawState, Precision};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::export::codegen::{CodeOptions, controller_module, write_module};
use pfc_workbench::engine::model::trajectory::SampledReference;
use pfc_workbench::engine::run::{ExternalLaw, Loop, METRICS, Metrics, SimResult};
use pfc_workbench::engine::scenario::simulate::simulate_strategy_external;
use pfc_workbench::engine::scenario::{CheckedScenario, simulate_strategy};

use crate::strict_cc::strict_cc;

/// The loop's index in the driver's commands.
fn index(which: Loop) -> usize {
    match which {
        Loop::Run => 0,
        Loop::Undisturbed => 1,
    }
}

/// The driver of `modules` (C identifiers): reads commands from its input, one per line, and
/// answers each `s` and `r` on a line of its own:
/// - `i m a y`: module `m`'s loop `a` (0 the run, 1 the undisturbed one) at rest, reading `y`;
/// - `s m a n y`: one step of it at sample `n` with the C planner's reference signals: the current;
/// - `r m n`: module `m`'s reference signals at sample `n`.
fn driver(modules: &[String]) -> String {
    let mut c = String::from("#include <stdio.h>\n#include <math.h>\n");
    for name in modules {
        let _ = writeln!(c, "#include \"{name}.h\"");
    }
    for (m, name) in modules.iter().enumerate() {
        let _ = writeln!(c, "static {name}_state s{m}[2];");
    }
    c.push_str("static void init(int m, int a, double y) {\n    switch (m) {\n");
    for (m, name) in modules.iter().enumerate() {
        let _ = writeln!(
            c,
            "    case {m}: {name}_init(&s{m}[a], ({name}_real)y); break;"
        );
    }
    c.push_str("    default: break;\n    }\n}\n");
    c.push_str("static double step(int m, int a, unsigned long n, double y) {\n    switch (m) {\n");
    for (m, name) in modules.iter().enumerate() {
        let upper = name.to_ascii_uppercase();
        let _ = writeln!(
            c,
            "    case {m}: {{\n        {name}_real w[{upper}_REFERENCES + 1];\n        \
             {name}_references(n, w);\n        return (double){name}_step(&s{m}[a], ({name}_real)y, w);\n    }}"
        );
    }
    c.push_str("    default: return NAN;\n    }\n}\n");
    c.push_str("static void references(int m, unsigned long n) {\n    int k;\n    switch (m) {\n");
    for (m, name) in modules.iter().enumerate() {
        let upper = name.to_ascii_uppercase();
        let _ = writeln!(
            c,
            "    case {m}: {{\n        {name}_real w[{upper}_REFERENCES + 1];\n        \
             {name}_references(n, w);\n        for (k = 0; k < {upper}_REFERENCES; ++k) {{\n            \
             printf(\"%.17g \", (double)w[k]);\n        }}\n        break;\n    }}"
        );
    }
    c.push_str("    default: break;\n    }\n    printf(\"\\n\");\n}\n");
    c.push_str(
        "int main(void) {\n    char op;\n    int m;\n    int a;\n    unsigned long n;\n    double y;\n    \
         while (scanf(\" %c %d\", &op, &m) == 2) {\n        \
         if (op == 'i' && scanf(\"%d %lf\", &a, &y) == 2) {\n            init(m, a, y);\n        \
         } else if (op == 's' && scanf(\"%d %lu %lf\", &a, &n, &y) == 3) {\n            \
         printf(\"%.17g\\n\", step(m, a, n, y));\n            fflush(stdout);\n        \
         } else if (op == 'r' && scanf(\"%lu\", &n) == 1) {\n            references(m, n);\n        \
         } else {\n            return 1;\n        }\n    }\n    return 0;\n}\n",
    );
    c
}

/// A scenario's generated modules compiled with their driver, in a folder of their own.
pub(crate) struct Compiled {
    _dir: tempfile::TempDir,
    exe: PathBuf,
    /// The modules' strategies and precisions, in the driver's order.
    modules: Vec<(Strategy, Precision)>,
}

impl Compiled {
    /// Generates the modules of `checked` for `modules` (with the planner) and compiles them.
    pub(crate) fn new(checked: &CheckedScenario, modules: &[(Strategy, Precision)]) -> Self {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let mut names = Vec::new();
        let mut sources = Vec::new();
        for &(strategy, precision) in modules {
            let options = CodeOptions {
                precision,
                planner: true,
                benchmark: false,
            };
            let module = controller_module(checked, strategy, options).expect("the law builds");
            let files = write_module(&module, dir.path()).expect("written");
            sources.push(files[1].clone());
            names.push(module.name);
        }
        let main = dir.path().join("driver.c");
        std::fs::write(&main, driver(&names)).expect("driver written");
        let exe = dir.path().join("driver");
        let out = strict_cc()
            .arg("-o")
            .arg(&exe)
            .arg(&main)
            .args(&sources)
            .output()
            .expect("the system C compiler (cc) runs");
        assert!(
            out.status.success(),
            "{names:?} must compile without warnings:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        Self {
            _dir: dir,
            exe,
            modules: modules.to_vec(),
        }
    }

    pub(crate) fn module(&self, strategy: Strategy, precision: Precision) -> usize {
        self.modules
            .iter()
            .position(|&m| m == (strategy, precision))
            .expect("a compiled module")
    }

    /// Runs the driver on `commands` (from a file: a pipe written while the driver's output
    /// fills its own would deadlock); its output lines.
    fn batch(&self, commands: &str) -> Vec<String> {
        let input = self.exe.with_extension("in");
        std::fs::write(&input, commands).expect("commands written");
        let out = Command::new(&self.exe)
            .stdin(Stdio::from(std::fs::File::open(&input).expect("commands")))
            .stdout(Stdio::piped())
            .output()
            .expect("the driver runs");
        assert!(out.status.success(), "the driver read every command");
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(str::to_owned)
            .collect()
    }

    /// The driver as a law in the engine's loop, answering one step at a time.
    fn lockstep(&self, module: usize) -> Lockstep {
        let mut child = Command::new(&self.exe)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("the driver starts");
        let stdin = child.stdin.take().expect("its input");
        let stdout = BufReader::new(child.stdout.take().expect("its output"));
        Lockstep {
            child,
            stdin,
            stdout,
            module,
            line: String::new(),
        }
    }
}

/// The C law closing the loop: each current asked of it, asked of the driver.
struct Lockstep {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    module: usize,
    line: String,
}

impl ExternalLaw for Lockstep {
    fn rest(&mut self, which: Loop, measured_m: f64) {
        writeln!(
            self.stdin,
            "i {} {} {measured_m:e}",
            self.module,
            index(which)
        )
        .expect("the driver reads");
    }

    fn current(&mut self, which: Loop, measured_m: f64, n: usize) -> f64 {
        writeln!(
            self.stdin,
            "s {} {} {n} {measured_m:e}",
            self.module,
            index(which)
        )
        .expect("the driver reads");
        self.stdin.flush().expect("the driver reads");
        self.line.clear();
        self.stdout
            .read_line(&mut self.line)
            .expect("the driver answers");
        parse(&self.line)
    }
}

impl Drop for Lockstep {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A number the driver printed (`nan`, `inf` included).
fn parse(text: &str) -> f64 {
    text.trim()
        .parse()
        .unwrap_or_else(|e| panic!("`{text}` is a number: {e}"))
}

/// The engine's own law as an external one: what it was given at each sample, recorded.
struct Recording<'a> {
    law: &'a ControlLaw,
    reference: SampledReference,
    states: [Option<LawState>; 2],
    /// The driver's commands for the same inputs, module `m` standing for `{m}`.
    commands: String,
}

impl ExternalLaw for Recording<'_> {
    fn rest(&mut self, which: Loop, measured_m: f64) {
        self.states[index(which)] = Some(self.law.rest_state(measured_m));
        let _ = writeln!(self.commands, "i {{m}} {} {measured_m:e}", index(which));
    }

    fn current(&mut self, which: Loop, measured_m: f64, n: usize) -> f64 {
        let _ = writeln!(self.commands, "s {{m}} {} {n} {measured_m:e}", index(which));
        let state = self.states[index(which)]
            .as_mut()
            .expect("at rest before the first step");
        self.law.step(state, measured_m, &self.reference, n)
    }
}

/// `strategy` on `checked` with the engine's law watched: the run and the driver's commands that
/// replay its inputs.
pub(crate) fn recorded(checked: &CheckedScenario, strategy: Strategy) -> (SimResult, String) {
    let controller = checked.controller(strategy).expect("the law builds");
    let law = &controller.law;
    let trajectory = checked.trajectory();
    let samples = checked.samples(&trajectory);
    let te = checked.get().simulation.sample_time_s;
    let mut recording = Recording {
        law,
        reference: trajectory.sampled(te, samples + law.horizon() + 1),
        states: [None, None],
        commands: String::new(),
    };
    let run = simulate_strategy_external(checked, strategy, &mut recording).expect("it runs");
    (run, recording.commands)
}

/// The largest magnitude of `values` (at least 1e-12).
fn peak(values: &[f64]) -> f64 {
    values.iter().fold(1e-12_f64, |m, v| m.max(v.abs()))
}

/// The largest difference of `a` and `b` sample by sample, relative to `b`'s peak.
pub(crate) fn gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / peak(b)
}

/// Every metric of `a` equal to `b`'s to `tolerance` of its size (a time to a microsecond).
fn same_metrics(a: &Metrics, b: &Metrics, tolerance: f64) -> Result<(), String> {
    if a.diverged_at_s != b.diverged_at_s {
        return Err(format!(
            "diverged at {:?} s, not {:?} s",
            a.diverged_at_s, b.diverged_at_s
        ));
    }
    for d in &METRICS {
        let (x, y) = (d.metric.value(a), d.metric.value(b));
        let equal = match (x, y) {
            (None, None) => true,
            (Some(x), Some(y)) => (x - y).abs() <= tolerance * x.abs().max(y.abs()).max(1e-6),
            _ => false,
        };
        if !equal {
            return Err(format!("{}: {x:?}, not {y:?}", d.key));
        }
    }
    Ok(())
}

/// What the C modules of one strategy on one scenario did against the engine.
#[derive(Debug)]
pub(crate) struct Proof {
    /// Planner signals' largest difference from the engine's, relative to each signal's peak.
    pub planner: f64,
    /// Currents replayed on the engine's inputs, largest difference relative to the peak.
    pub replay: f64,
    /// Currents of the C law closing the loop, largest difference relative to the peak (if it
    /// closed the loop).
    pub closed_loop: Option<f64>,
    /// The closed loop's metrics against `simulate`'s (if it closed the loop).
    pub metrics: Option<Result<(), String>>,
    /// The engine's run.
    pub run: SimResult,
}

/// Proves `strategy`'s double-precision module of `compiled` against the engine on `checked`,
/// the C law closing the loop too if `closing`; `None` when the engine refuses the strategy's
/// tuning.
pub(crate) fn prove(
    compiled: &Compiled,
    checked: &CheckedScenario,
    strategy: Strategy,
    closing: bool,
) -> Option<Proof> {
    let m = compiled.module(strategy, Precision::Double);
    let engine = simulate_strategy(checked, strategy).ok()?;
    let (watched, commands) = recorded(checked, strategy);
    assert_eq!(
        watched.traces.current_a, engine.traces.current_a,
        "the engine's law through the external hook is the engine's run"
    );
    let own = replayed(compiled, m, &commands);
    assert_eq!(own.len(), engine.traces.len(), "one current per sample");
    let (closed_loop, metrics) = if closing {
        let mut lockstep = compiled.lockstep(m);
        let closed = simulate_strategy_external(checked, strategy, &mut lockstep).expect("it runs");
        let currents = if closed.traces.len() == engine.traces.len() {
            gap(&closed.traces.current_a, &engine.traces.current_a)
        } else {
            f64::INFINITY
        };
        (
            Some(currents),
            Some(same_metrics(&closed.metrics, &engine.metrics, 1e-9)),
        )
    } else {
        (None, None)
    };
    Some(Proof {
        planner: planner_gap(compiled, checked, strategy),
        replay: gap(&own, &engine.traces.current_a),
        closed_loop,
        metrics,
        run: engine,
    })
}

/// Module `m` of `compiled` replaying the engine's inputs `commands`: the currents of the run's
/// own loop (a disturbed run steps the undisturbed loop beside it, whose answers are left out).
pub(crate) fn replayed(compiled: &Compiled, m: usize, commands: &str) -> Vec<f64> {
    let answers = compiled.batch(&commands.replace("{m}", &m.to_string()));
    commands
        .lines()
        .filter(|l| l.starts_with('s'))
        .zip(&answers)
        .filter(|(l, _)| l.split_whitespace().nth(2) == Some("0"))
        .map(|(_, c)| parse(c))
        .collect()
}

/// The C planner's reference signals of `strategy` against the engine's, over the run and past
/// it, each relative to its signal's peak.
fn planner_gap(compiled: &Compiled, checked: &CheckedScenario, strategy: Strategy) -> f64 {
    let m = compiled.module(strategy, Precision::Double);
    let controller = checked.controller(strategy).expect("the law builds");
    let trajectory = checked.trajectory();
    let samples = checked.samples(&trajectory) + 10;
    let te = checked.get().simulation.sample_time_s;
    let reference = trajectory.sampled(te, samples + controller.horizon() + 1);
    let step = (samples / 400).max(1);
    let at: Vec<usize> = (0..samples).step_by(step).collect();
    let commands: String = at.iter().map(|n| format!("r {m} {n}\n")).collect();
    let lines = compiled.batch(&commands);
    let signals = &controller.law.references;
    let mut worst = 0.0_f64;
    for (k, signal) in signals.iter().enumerate() {
        let engine: Vec<f64> = at.iter().map(|&n| signal.sample(&reference, n)).collect();
        let c: Vec<f64> = lines
            .iter()
            .map(|l| parse(l.split_whitespace().nth(k).expect("every signal")))
            .collect();
        worst = worst.max(gap(&c, &engine));
    }
    worst
}

/// Every strategy in double precision.
pub(crate) fn all_modules() -> Vec<(Strategy, Precision)> {
    Strategy::ALL
        .iter()
        .map(|&s| (s, Precision::Double))
        .collect()
}

/// Asserts `proof` within the double-precision bounds.
pub(crate) fn assert_proven(proof: &Proof, what: &str) {
    assert!(
        proof.planner <= 1e-12,
        "{what}: planner {:e}",
        proof.planner
    );
    assert!(proof.replay <= 1e-9, "{what}: replay {:e}", proof.replay);
    if let Some(closed) = proof.closed_loop {
        assert!(closed <= 1e-9, "{what}: closed loop {closed:e}");
    }
    if let Some(Err(e)) = &proof.metrics {
        panic!("{what}: the closed loop's metrics differ from simulate's: {e}");
    }
}
