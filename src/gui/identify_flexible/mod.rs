//! The "Identify flexible model" window: the engine's frequency-response identification of the
//! flexible axis (the two-mass model of eq. 1-2, or a chain of masses with more modes) from a
//! measured experiment, a measured frequency response or the experiment simulated on the
//! scenario's plant, and "Apply to plant" through the normal, undoable scenario edit.
//!
//! The experiment is [`simulate_experiment`](crate::engine::identification::simulate_experiment),
//! the estimate and the fit [`identify_flexible_watched`](crate::engine::identification::identify_flexible_watched)
//! (the command line's `excite --simulate` and `identify --flexible [--band] [--modes]`), a
//! measured response's fit
//! [`identify_flexible_from_frf_watched`](crate::engine::identification::identify_flexible_from_frf_watched)
//! (`identify --frf`). The window chooses the record, the noise, the band and the model's order,
//! and runs the fit on a worker when they change ([`FlexibleWindow::refresh`], run by the
//! workbench after the layout), showing its stage, its time and Cancel while the last result
//! stays greyed; it draws the model the fit gives, the engine's measured and fitted responses,
//! their coherence and the modes. Nothing here estimates or fits.
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `fitting`: what a fit depends on (the record, the band, the model's order), its work on the
//!   worker and the progress line.
//! - `results`, `plots`: the model shown and the stages behind it, and the responses.
//! - `window`: the window's state ([`FlexibleWindow`]) and when a fit starts.
//! - `options`: the record, noise, band and order controls.
//! - `apply`: Apply to plant, gated by the engine's concerns, and the notches.
//! - `layout`: the window laid out.

mod apply;
mod fitting;
mod layout;
mod options;
mod plots;
mod results;
mod window;

pub(super) use window::FlexibleWindow;
