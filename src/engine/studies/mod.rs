//! What an engineer asks of many runs: the paper's comparison and its cell-by-cell fidelity,
//! parameter sweeps, the jerk-time designer, the vibration-suppression designer (the jerk time
//! beside the input shapers), robustness envelopes, auto-tuning and the co-design of the move,
//! and regression checks of tuned sets.

//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `compare`: the paper's comparison of every strategy against the industrial one
//!   ([`Comparison`]) and the scorecard of a set of runs ([`scorecard`]).
//! - `fidelity`: that comparison cell by cell against the paper's own figures ([`Fidelity`]).
//! - `jerk`: the jerk-time designer ([`sweep_jerk_time`], [`frequency_robustness`]).
//! - `suppression`: the vibration-suppression designer, the jerk time beside the input shapers
//!   ([`Suppressor`], [`suppression_study`]).
//! - `map`: the move map, strokes by payloads ([`run_map`]).
//! - `autotune/`: auto-tuning and the co-design of the move ([`autotune`], [`fastest_moves`]).
//! - `envelope`: robustness envelopes over plant mismatches ([`run_envelope`]).
//! - `sweep`: parameter sweeps over scenario fields ([`run_sweep`]).
//! - `regression`: tuned sets as regression checks, and the one writer of a changed scenario
//!   ([`verify_expected`], [`write_scenario`]).

mod autotune;
mod compare;
mod envelope;
mod fidelity;
mod jerk;
mod map;
mod regression;
mod suppression;
mod sweep;

pub use autotune::{
    AutoTuneConfig, AutoTuneResult, COST_EXPLAINED, Constraint, DEFAULT_MARGIN, MoveSearch,
    Objective, Score, SpecMargins, Verification, WorstPlant, autotune, fastest_moves,
};
pub use compare::{
    Case, Comparison, Relative, ScoreRow, scorecard, scorecard_csv, scorecard_markdown,
};
pub use envelope::{
    Envelope, MismatchRanges, Sampling, TraceBand, WorstCase, run_envelope,
    run_envelope_with_progress,
};
pub use fidelity::{
    ALTERNATIVE_READINGS, Fidelity, FidelityCell, Figure, NO_OSCILLATION_BELOW_M, PAPER_CELLS,
    PaperCell, PaperValue, Reading, best_reading_markdown, paper_cell, under_readings,
};
pub use jerk::{
    FrequencyPoint, JerkDesignConfig, JerkPoint, JerkSweep, frequency_robustness, sweep_jerk_time,
};
pub use map::{
    MapCell, MapConfig, MapLayer, MapQuantity, linear_steps, logarithmic_steps, map_cell_scenario,
    map_csv, run_map,
};
pub use regression::{
    Deviation, StaleExpectations, bless_expected, scenario_to_write, verify_expected,
    write_scenario,
};
pub use suppression::{
    KLIPPER_DAMPINGS, KLIPPER_DESIGN_DAMPING, KlipperRow, LoopPoint, SecondMode, SuppressionConfig,
    SuppressionStudy, Suppressor, SuppressorRow, ToleranceBand, ideal_curves, klipper_basis,
    klipper_basis_over, second_shaper_note, suppression_study,
};
pub use sweep::{
    MAX_SWEEP_STEPS, Shard, ShardError, SweepAxis, SweepAxisError, SweepRow, run_sweep,
    shard_range, sweep_csv, sweep_grid_len, validate_sweep_axis,
};
