//! Place notches on the shipped axes: on every built-in preset and the embedded default
//! scenario, for every strategy, each resonance either gets a notch or a named reason, and the
//! reason agrees with the margins the stability analysis reads independently (a phase-stabilised
//! mode only where the loop is stable and its crossovers there keep the rule's phase margin; a
//! gain-stabilised one only where `|L|` stays the target below 1). The phase budget
//! (`tuning.filters.phase_budget_deg`) changes the outcome where it binds; a notch added by hand
//! goes to the resonance whose margin is least.

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{
    MIN_MODE_PHASE_MARGIN_DEG, ModeVerdict, analyse, place_notches, worst_mode_margin,
};
use pfc_workbench::engine::scenario::{Scenario, presets, schema};

#[path = "common/open_loop.rs"]
mod open_loop;
use open_loop::peak_db_over;

/// The margin asked \[dB].
const TARGET_DB: f64 = 6.0;

/// The scenarios the workbench ships: every built-in preset and the default.
fn shipped() -> Vec<(String, Scenario)> {
    presets::keys()
        .into_iter()
        .map(|k| {
            let s = presets::builtin(&k).expect("a built-in").get().clone();
            (k, s)
        })
        .chain(std::iter::once((
            "embedded default".to_owned(),
            presets::default_scenario(),
        )))
        .collect()
}

#[test]
fn on_every_shipped_axis_each_mode_gets_a_notch_or_a_reason_the_margins_agree_with() {
    let mut phase_stabilised = 0;
    for (name, s) in shipped() {
        let checked = s.clone().check().expect("a shipped scenario checks");
        for &strategy in Strategy::ALL {
            let placed = place_notches(&checked, strategy, TARGET_DB).expect("placed");
            let analysis = analyse(&checked, strategy).expect("analysed");
            assert!(
                placed.stability_known,
                "{name} {strategy:?}: the plants' poles"
            );
            for m in &placed.modes {
                let at = format!("{name} {strategy:?} mode {:.2} Hz", m.frequency_hz);
                let peak_db = peak_db_over(&analysis, m.band_hz);
                match m.verdict {
                    ModeVerdict::Notched => {
                        assert!(m.notch.is_some(), "{at}: notched has its notch");
                        assert!(
                            placed.phase_lost_deg <= placed.phase_budget_deg + 1e-9,
                            "{at}: {:.2}° lost, budget {}°",
                            placed.phase_lost_deg,
                            placed.phase_budget_deg
                        );
                    }
                    ModeVerdict::GainStabilised => {
                        assert!(m.notch.is_none(), "{at}");
                        assert!(
                            m.margin_without_db >= TARGET_DB,
                            "{at}: {:.2} dB",
                            m.margin_without_db
                        );
                        // The analysis's own grid reads at most the placement's band peak.
                        assert!(
                            peak_db <= -TARGET_DB + 0.05,
                            "{at}: |L| peaks {peak_db:.2} dB"
                        );
                    }
                    ModeVerdict::PhaseStabilised {
                        phase_margin_deg,
                        notch_cost_deg,
                    } => {
                        phase_stabilised += 1;
                        assert!(m.notch.is_none(), "{at}");
                        assert!(
                            m.margin_without_db < TARGET_DB && peak_db > -TARGET_DB,
                            "{at}: short of the margin ({peak_db:.2} dB)"
                        );
                        assert!(notch_cost_deg.is_none_or(|c| c > placed.phase_budget_deg));
                        assert!(
                            phase_margin_deg >= MIN_MODE_PHASE_MARGIN_DEG,
                            "{at}: {phase_margin_deg:.1}°"
                        );
                        // The margins table agrees: the loop stable, every crossover near the
                        // mode at least the mode's margin from −1, and the table's own phase
                        // margin above the rule.
                        assert!(analysis.stable, "{at}: the margins say unstable");
                        let table = analysis.margins.phase_margin.expect("a crossover");
                        assert!(
                            table.margin_deg.abs() >= MIN_MODE_PHASE_MARGIN_DEG,
                            "{at}: table's phase margin {table:?}"
                        );
                        let near: Vec<f64> = analysis
                            .margins
                            .phase_margins
                            .iter()
                            .filter(|c| {
                                c.frequency_hz > m.band_hz.0 / 1.5
                                    && c.frequency_hz < m.band_hz.1 * 1.5
                                    && c.frequency_hz > table.frequency_hz * 1.2
                            })
                            .map(|c| c.margin_deg.abs())
                            .collect();
                        assert!(!near.is_empty(), "{at}: |L| crosses 1 near the mode");
                        assert!(
                            near.iter().all(|&pm| pm >= phase_margin_deg - 1.0),
                            "{at}: the nominal crossovers {near:?} vs the least {phase_margin_deg:.1}°"
                        );
                        let text = placed.notch_text(m);
                        assert!(
                            text.starts_with("no notch needed: phase-stabilised"),
                            "{at}: {text}"
                        );
                    }
                    ModeVerdict::OverBudget { .. }
                    | ModeVerdict::OutOfReach
                    | ModeVerdict::NoSection => {
                        panic!("{at}: a shipped axis's mode left short: {m:?}")
                    }
                }
            }
            // What is said in red is only a notch short of its margin.
            for c in &placed.concerns {
                assert!(c.contains("with its notch"), "{name} {strategy:?}: {c}");
            }
        }
    }
    assert!(phase_stabilised >= 10, "the load's mode under the cascades");
}

#[test]
fn the_default_scenarios_load_mode_is_phase_stabilised_under_its_strategy_and_no_concern() {
    let s = presets::default_scenario();
    let checked = s.clone().check().expect("checks");
    let placed = place_notches(&checked, s.strategy, TARGET_DB).expect("placed");
    let [mode] = placed.modes.as_slice() else {
        panic!("one resonance: {:?}", placed.modes);
    };
    assert!((mode.frequency_hz - 16.37).abs() < 0.01, "{mode:?}");
    assert!(
        matches!(mode.verdict, ModeVerdict::PhaseStabilised { .. }),
        "{mode:?}"
    );
    assert!(placed.concerns.is_empty(), "{:?}", placed.concerns);
    assert!(placed.filters.is_empty(), "nothing placed");
}

/// The gantry with composite PFC and the phase budget `budget_deg` \[deg] set by its path, as
/// `--set` sets it.
fn composite_gantry(budget_deg: &str) -> Scenario {
    let mut s = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    schema::find("tuning.filters.phase_budget_deg")
        .expect("a schema row")
        .assign(&mut s, budget_deg)
        .expect("a number");
    s
}

#[test]
fn the_phase_budget_decides_the_load_modes_notch_where_it_binds() {
    // On the gantry, composite PFC's load mode (15.18 Hz) needs a notch costing 15.5° at the
    // crossover: over the default 15° it is left phase-stabilised, at 20° it is notched.
    let mode_at = |budget: &str| {
        let s = composite_gantry(budget);
        let checked = s.check().expect("checks");
        let placed = place_notches(&checked, Strategy::CompositePfc, TARGET_DB).expect("placed");
        let mode = placed
            .modes
            .iter()
            .find(|m| (m.frequency_hz - 15.18).abs() < 0.01)
            .expect("the load's mode")
            .clone();
        (placed, mode)
    };
    let (tight, mode) = mode_at("15");
    let ModeVerdict::PhaseStabilised {
        notch_cost_deg: Some(cost),
        ..
    } = mode.verdict
    else {
        panic!("over the budget, phase-stabilised: {mode:?}");
    };
    assert!(
        cost > 15.0 && cost < 20.0,
        "the notch would cost {cost:.2}°"
    );
    assert!(tight.filters.is_empty(), "nothing placed");
    assert!(
        tight.notch_text(&mode).contains(&format!("{cost:.1}°"))
            && tight.notch_text(&mode).contains("15.0° phase budget"),
        "says the budget and the cost: {}",
        tight.notch_text(&mode)
    );
    let (loose, mode) = mode_at("20");
    assert_eq!(mode.verdict, ModeVerdict::Notched, "{mode:?}");
    assert!(mode.margin_with_db >= TARGET_DB - 1e-9, "{mode:?}");
    assert!(
        loose.phase_lost_deg > 15.0 && loose.phase_lost_deg <= 20.0,
        "{:.2}° lost",
        loose.phase_lost_deg
    );
    assert_eq!(loose.phase_budget_deg, 20.0);
    // The field is checked: beyond its range it is refused, naming it.
    let err = composite_gantry("120").check().expect_err("over 90°");
    assert!(
        err.to_string().contains("tuning.filters.phase_budget_deg"),
        "{err}"
    );
}

#[test]
fn a_notch_added_by_hand_goes_to_the_mode_whose_margin_is_least_not_the_highest() {
    let s = presets::builtin("gantry_two_modes").expect("the preset");
    for &strategy in Strategy::ALL {
        let worst = worst_mode_margin(&s, strategy)
            .expect("analysed")
            .expect("a resonance above the crossover");
        // The load's mode (15.18 Hz, short of the margin) and not the tool's (40.26 Hz, 9.5 dB
        // or more).
        assert!(
            (worst.frequency_hz - 15.18).abs() < 0.01 && worst.margin_db < TARGET_DB,
            "{strategy:?}: {worst:?}"
        );
        let placed = place_notches(&s, strategy, TARGET_DB).expect("placed");
        let least = placed
            .modes
            .iter()
            .min_by(|a, b| a.margin_without_db.total_cmp(&b.margin_without_db))
            .expect("modes");
        assert!(
            (least.frequency_hz - worst.frequency_hz).abs() < 1e-9,
            "{strategy:?}: the placement's least margin is there too"
        );
    }
}
