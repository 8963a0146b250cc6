//! The three time plots side by side (motor, load, current), sharing one time axis and cursor,
//! under one legend.
//!
//! The plots borrow the engine's traces: each series is decimated to the plot's pixel width
//! (min/max per pixel column over the visible time range, coarser outside it) and cached until
//! the runs, the view or the visible range change; drawing passes the cached points borrowed.
//! Besides that decimation, nothing is computed here: the error views (ref − x1, x2 − target,
//! x2 − x1) are the engine's [`Traces`](crate::engine::run::Traces) methods, in mm. A
//! measured trace, when imported, is drawn as a dashed line in the text colour, labelled
//! "measured", in each plot whose signal it holds.
//!
//! Hovering a plot reads each shown trace at the pointer's time, interpolated between its two
//! samples around it (never the pointer's height). The legend stands above the plots, outside
//! them, in one order for all three. Pinned runs are drawn only for the strategies whose run has
//! changed since they were pinned. The "settling" window shows the end of the move and what
//! follows it, each y axis fitted to the traces there.
//!
//! This file holds the plots' state, what they draw from and a plot's prepared series; the parts:
//!
//! | part | what it is |
//! |---|---|
//! | `layout` | [`PlotsState::ui`]: the time window switch, the columns or the stack, each plot's header, axes and items |
//! | `legend` | the one legend above the plots, drawn as egui items (one per entry for screen readers) |
//! | `series` | the decimated lines and marks of a plot, cached by what they depend on, and the decimation |
//! | `readout` | the hover read-out: each shown trace's value at the pointer's time |

use egui::{Color32, Id, Rect};
use egui_plot::{PlotBounds, PlotPoint};

use super::measured::Measured;
use super::simulator::RunSet;
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Trajectory;

mod layout;
mod legend;
mod readout;
mod series;

pub(super) use series::decimate;

/// The three plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    Motor,
    Load,
    Current,
}

/// One decimated line.
#[derive(Debug)]
struct Series {
    name: String,
    color: Color32,
    width: f32,
    dashed: bool,
    /// Drawn in the theme's strongest text colour (the measured trace) instead of `color`.
    ink: bool,
    points: Vec<PlotPoint>,
}

/// What a plot draws besides its lines.
#[derive(Debug, Default)]
struct Prepared {
    key: u64,
    series: Vec<Series>,
    /// Cycle-time markers: (name, colour, t \[s]).
    markers: Vec<(String, Color32, f64)>,
    /// End of the planned move \[s].
    move_end_s: Option<f64>,
    /// The run's time span \[s], included by every plot so that their time axes stay equal.
    span_s: [f64; 2],
    /// A tolerance band ±value in the plot's unit.
    band: Option<f64>,
    /// Horizontal limits ±value in the plot's unit.
    limit: Option<f64>,
    /// The bounds of the settling window, when it is chosen.
    settling: Option<PlotBounds>,
}

/// Plot state kept between frames: the visible time range and the decimated series.
#[derive(Debug, Default)]
pub struct PlotsState {
    x_range: Option<[f64; 2]>,
    prepared: [Prepared; 3],
    /// Each plot's bounds as last drawn.
    bounds: [Option<PlotBounds>; 3],
    /// Each plot's area on the screen as last drawn (inside its axes).
    frames: [Option<Rect>; 3],
    /// Each plot's settling bounds last applied (their hash; 0: none).
    fitted: [u64; 3],
    /// Clicks on "settling", so that a click fits the axes again.
    refits: u64,
    changed: Changed,
}

/// The strategies whose pinned run differs from the current one, for one pair of run sets.
#[derive(Debug, Default)]
struct Changed {
    ids: Option<(u64, u64)>,
    strategies: Vec<Strategy>,
}

/// The narrowest plot drawn beside the others \[points]; below three of these the plots stack.
pub(super) const MIN_PLOT_WIDTH: f32 = 300.0;

/// The lowest plot drawn when the plots stack \[points]; below it the stack scrolls.
const MIN_PLOT_HEIGHT: f32 = 180.0;

/// What the three plots draw from, this frame.
struct Inputs<'a> {
    runs: &'a RunSet,
    pinned: Pinned<'a>,
    measured: Option<&'a Measured>,
    /// The number of the mass the load traces follow (2, or a chain's end effector).
    load: usize,
    planner: Trajectory,
    link: Id,
}

/// The pinned runs and the strategies of theirs that are drawn.
type Pinned<'a> = Option<(&'a RunSet, &'a [Strategy])>;
