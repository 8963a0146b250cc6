//! The caption that names a scenario under a figure, in a report or in a screenshot, so that a
//! picture explains itself: the scenario's name, the strategies shown and the tuned one, the
//! move, the plant (with its current loop and encoder when they are on), the sample time and the
//! tuning of each strategy shown.
//!
//! One function, [`caption`], for the window's status bar and the headless report. It formats
//! the scenario's values (SI inside, mm, ms, kg and kN/m in the text); it computes nothing.

use std::fmt;

use super::Scenario;
use super::strategies::CaptionFormat;
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::ModeShaper;

/// A scenario's caption in three lines: what is shown, the set-up, the tuning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Caption {
    /// `PFC Workbench · “name” · shown: … · tuned: …`.
    pub title: String,
    /// The move, the plant (its current loop and encoder when on) and the sample time.
    pub setup: String,
    /// The tuning of each strategy shown (of the tuned strategy when none is shown).
    pub tuning: String,
}

impl Caption {
    /// The three lines, in order.
    #[must_use]
    pub fn lines(&self) -> [&str; 3] {
        [&self.title, &self.setup, &self.tuning]
    }

    /// The three lines joined by ` · `, for a status bar or a Markdown paragraph.
    #[must_use]
    pub fn one_line(&self) -> String {
        self.lines().join(" · ")
    }
}

impl fmt::Display for Caption {
    /// The three lines, one per line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}\n{}\n{}", self.title, self.setup, self.tuning)
    }
}

/// `value` with `digits` significant digits (none dropped before the decimal point).
#[must_use]
fn significant(value: f64, digits: usize) -> String {
    if !value.is_finite() {
        return "—".to_owned();
    }
    let magnitude = if value == 0.0 {
        0
    } else {
        value.abs().log10().floor() as i64
    };
    let decimals = (digits as i64 - 1 - magnitude).clamp(0, 9) as usize;
    format!("{value:.decimals$}")
}

/// A shaper designed for one mode, in words: `ZV shaper at 40.3 Hz (ζ 0.02)`.
#[must_use]
pub fn mode_shaper_text(shaper: &ModeShaper) -> String {
    format!(
        "{} shaper at {} Hz (ζ {})",
        shaper.kind.label(),
        significant(shaper.frequency_hz, 3),
        significant(shaper.damping_ratio, 2)
    )
}

/// A duration in s, written in ms with three significant digits.
fn ms(value_s: f64) -> String {
    format!("{} ms", significant(value_s * 1e3, 3))
}

/// One strategy's tuning, named as its descriptor's caption terms say: `PFC CLRT 40.0 ms`.
fn tuning_text(s: &Scenario, strategy: Strategy) -> String {
    let d = strategy.descriptor();
    let mut text = format!("{} ", d.label);
    for term in d.caption {
        let value = term.row.number(s).unwrap_or(f64::NAN);
        text.push_str(term.text);
        text.push_str(&match term.format {
            CaptionFormat::Milliseconds => ms(value),
            CaptionFormat::Significant(unit) => format!("{} {unit}", significant(value, 3)),
        });
    }
    text
}

/// The caption of `scenario` with the strategies `shown` (in their order).
#[must_use]
pub fn caption(scenario: &Scenario, shown: &[Strategy]) -> Caption {
    let s = scenario;
    let names: Vec<&str> = shown.iter().map(|s| s.label()).collect();
    let names = if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    };
    let title = format!(
        "PFC Workbench · “{}” · shown: {names} · tuned: {}",
        s.name,
        s.strategy.label()
    );
    let p = &s.plant;
    let extra = if p.extra_load_on {
        format!(" + {} kg extra load", significant(p.extra_load_kg, 3))
    } else {
        String::new()
    };
    // The plant's departures from the paper's ideal drive, when on.
    let drive: String = [
        p.current_loop_bandwidth_hz
            .map(|bw| format!(", current loop {} Hz", significant(bw, 3))),
        p.encoder_resolution_m
            .map(|r| format!(", encoder {} µm", significant(r * 1e6, 3))),
    ]
    .into_iter()
    .flatten()
    .collect();
    let tr = &s.trajectory;
    let shaper = match tr.designed_shaper().and(tr.shaper) {
        Some(kind) => format!(
            ", {} shaper at {} Hz (ζ {})",
            kind.label(),
            significant(tr.shaper_frequency_hz, 3),
            significant(tr.shaper_damping_ratio, 2)
        ),
        None => String::new(),
    };
    let second = match tr.designed_shaper().and(tr.second_shaper) {
        Some(m) => format!(", {}", mode_shaper_text(&m)),
        None => String::new(),
    };
    let shaper = format!("{shaper}{second}");
    let setup = format!(
        "{} {} mm, Tj {}{shaper} · m1 {} kg, m2 {} kg{extra}, k {} kN/m{drive} · Te {}",
        s.trajectory.profile.label(),
        significant(s.trajectory.stroke_m * 1e3, 4),
        ms(s.trajectory.jerk_time_s),
        significant(p.m1_kg, 3),
        significant(p.m2_kg, 3),
        significant(p.stiffness_n_per_m * 1e-3, 4),
        ms(s.simulation.sample_time_s),
    );
    let tuned = [s.strategy];
    let listed = if shown.is_empty() { &tuned[..] } else { shown };
    let tuning = listed
        .iter()
        .map(|&strategy| tuning_text(s, strategy))
        .collect::<Vec<_>>()
        .join("; ");
    Caption {
        title,
        setup,
        tuning,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn the_caption_names_the_scenario_the_move_the_plant_and_each_shown_tuning() {
        let mut s = presets::default_scenario();
        s.name = "axis 3".to_owned();
        s.plant.extra_load_on = true;
        s.plant.extra_load_kg = 12.0;
        let c = caption(&s, &[Strategy::Industrial, Strategy::Pfc]);
        assert!(c.title.contains("“axis 3”"), "{}", c.title);
        assert!(
            c.title.contains("shown: Industrial P/PI, PFC"),
            "{}",
            c.title
        );
        assert!(
            c.title.contains(&format!("tuned: {}", s.strategy.label())),
            "{}",
            c.title
        );
        let tj = format!("Tj {}", ms(s.trajectory.jerk_time_s));
        assert!(c.setup.contains(&tj), "{} has {tj}", c.setup);
        assert!(!c.setup.contains("shaper"), "{}", c.setup);
        let mut shaped = s.clone();
        shaped.trajectory.shaper = Some(crate::engine::model::shaper::ShaperKind::Zvd);
        let setup = caption(&shaped, &[]).setup;
        assert!(
            setup.contains(", ZVD shaper at 12.7 Hz (ζ 0.030)"),
            "{setup}"
        );
        assert!(c.setup.contains("+ 12.0 kg extra load"), "{}", c.setup);
        assert!(
            !c.setup.contains("current loop") && !c.setup.contains("encoder"),
            "an ideal drive says nothing: {}",
            c.setup
        );
        let mut drive = s.clone();
        drive.plant.current_loop_bandwidth_hz = Some(800.0);
        drive.plant.encoder_resolution_m = Some(1e-6);
        let setup = caption(&drive, &[]).setup;
        assert!(
            setup.contains("k 127.0 kN/m, current loop 800 Hz, encoder 1.00 µm · Te"),
            "{setup}"
        );
        assert!(
            c.setup
                .contains(&format!("Te {}", ms(s.simulation.sample_time_s))),
            "{}",
            c.setup
        );
        let clrt = format!("PFC CLRT {}", ms(s.tuning.pfc.clrt_s));
        assert!(c.tuning.contains(&clrt), "{} has {clrt}", c.tuning);
        assert!(c.tuning.starts_with("Industrial P/PI kp "), "{}", c.tuning);
        assert!(
            !c.tuning.contains("Cascaded"),
            "a hidden strategy's tuning is left out: {}",
            c.tuning
        );
        assert_eq!(c.to_string().lines().count(), 3, "three lines for a figure");
        assert_eq!(
            c.one_line(),
            format!("{} · {} · {}", c.title, c.setup, c.tuning),
            "one line for a status bar"
        );
    }

    #[test]
    fn with_nothing_shown_the_caption_gives_the_tuned_strategys_tuning() {
        let s = presets::default_scenario();
        let c = caption(&s, &[]);
        assert!(c.title.contains("shown: none"), "{}", c.title);
        assert!(
            c.tuning.starts_with(s.strategy.label()),
            "{} names {}",
            c.tuning,
            s.strategy.label()
        );
    }

    #[test]
    fn significant_digits_keep_the_integer_part() {
        assert_eq!(significant(78.83, 3), "78.8", "three digits");
        assert_eq!(significant(0.5, 3), "0.500", "below one");
        assert_eq!(
            significant(1234.5, 3),
            "1234",
            "nothing dropped before the point"
        );
        assert_eq!(significant(0.0, 3), "0.00", "zero");
        assert_eq!(significant(f64::NAN, 3), "—", "not a number");
    }
}
