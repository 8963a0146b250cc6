//! What the tests of notch placement read from an analysed loop, independently of the placement.

use pfc_workbench::engine::linear::LoopAnalysis;

/// The analysed open loop's largest `|L|` over `band` \[dB].
pub(crate) fn peak_db_over(analysis: &LoopAnalysis, band: (f64, f64)) -> f64 {
    analysis
        .open_loop
        .iter()
        .filter(|p| (band.0..=band.1).contains(&p.frequency_hz))
        .map(|p| p.magnitude_db)
        .fold(f64::NEG_INFINITY, f64::max)
}
