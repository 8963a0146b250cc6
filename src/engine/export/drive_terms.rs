//! A tuned set in drive terms: the numbers an engineer types into a drive or pastes into a
//! controller, per strategy, as a table (Markdown, CSV) and as C constants.
//!
//! Industrial cascade: `kp` [1/s], `kv` [A/(m/s)], `τv` \[s], feed-forward switches. PFC loops:
//! the per-sample law `u(n) = k0·(c(n) − yP(n)) + Σ v_j·(c(n+h_j) − c(n)) − vxᵀ·xM(n)` (or with
//! `Σ km·c_m` for polynomial set-points), `α`, the coincidence points and the discrete model
//! `xM(n+1) = F·xM(n) + G·u(n)`, `yM = C·xM`.

use std::fmt::Write as _;

use crate::engine::control::pfc::PfcDesign;
use crate::engine::control::strategy::{Controller, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::strategies::DriveTerm;

/// The formats a [`DriveTable`] is written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExportFormat {
    /// A Markdown table.
    #[default]
    Markdown,
    /// CSV with a header.
    Csv,
    /// A C header of `static const double` constants.
    C,
}

impl ExportFormat {
    /// Every format, in the order a front end offers them.
    pub const ALL: [Self; 3] = [Self::Markdown, Self::Csv, Self::C];

    /// The format's name, as the command line takes it (`markdown`, `csv`, `c`).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Markdown => "markdown",
            Self::Csv => "csv",
            Self::C => "c",
        }
    }

    /// What the format is, in a few words.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Self::Markdown => "A Markdown table",
            Self::Csv => "CSV with a header",
            Self::C => "A C header of `static const double` constants",
        }
    }

    /// The file extension of the format, without the dot (`md`, `csv`, `h`).
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            Self::Markdown => "md",
            Self::Csv => "csv",
            Self::C => "h",
        }
    }

    /// The format a file name ending in `.extension` asks for (`md`, `csv` or `h`, in any
    /// case), or `None` for any other extension.
    #[must_use]
    fn from_extension(extension: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|f| f.extension().eq_ignore_ascii_case(extension))
    }

    /// The format of the file `path` by its extension (`md`, `csv` or `h`, in any case), or `None`
    /// for any other extension or none.
    #[must_use]
    pub fn from_path(path: &std::path::Path) -> Option<Self> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Self::from_extension)
    }
}

/// One exported number.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveParameter {
    /// The strategy.
    pub strategy: Strategy,
    /// The loop within it (`position`, `speed`, `global`).
    pub loop_name: &'static str,
    /// A C identifier-friendly name, e.g. `k0`, `vx_1`, `F_0_1`.
    pub name: String,
    /// The value, SI.
    pub value: f64,
    /// Its unit.
    pub unit: String,
    /// What it is.
    pub meaning: String,
}

/// The drive parameters of every strategy of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveTable {
    /// Sample time the gains are for \[s].
    pub sample_time_s: f64,
    /// Every parameter, strategy by strategy.
    pub parameters: Vec<DriveParameter>,
}

fn push_pfc(
    out: &mut Vec<DriveParameter>,
    strategy: Strategy,
    loop_name: &'static str,
    d: &PfcDesign,
    units: (&str, &str),
) {
    let (u, y) = units;
    let mut p = |name: String, value: f64, unit: String, meaning: &str| {
        out.push(DriveParameter {
            strategy,
            loop_name,
            name,
            value,
            unit,
            meaning: meaning.to_owned(),
        });
    };
    p(
        "alpha".into(),
        d.alpha,
        "-".into(),
        "reference trajectory decay per sample, exp(-3 Te/CLRT)",
    );
    p(
        "k0".into(),
        d.k0,
        format!("{u}/{y}"),
        "gain on the error c(n) - yP(n)",
    );
    for (j, (&h, v)) in d.points.iter().zip(&d.v).enumerate() {
        p(
            format!("h_{j}"),
            f64::from(h),
            "samples".into(),
            "coincidence point",
        );
        p(
            format!("v_{j}"),
            *v,
            format!("{u}/{y}"),
            "gain on the set-point increment c(n+h_j) - c(n)",
        );
    }
    for (m, km) in d.km.iter().enumerate() {
        p(
            format!("km_{}", m + 1),
            *km,
            format!("{u}/{y}"),
            "gain on the set-point polynomial coefficient c_m",
        );
    }
    let order = d.order;
    for r in 0..order {
        p(
            format!("vx_{r}"),
            d.vx[r],
            format!("{u}/state"),
            "state gain, subtracted: - vx . xM(n)",
        );
        p(
            format!("G_{r}"),
            d.g[r],
            format!("state/{u}"),
            "model input matrix",
        );
        p(
            format!("C_{r}"),
            d.c[r],
            format!("{y}/state"),
            "model output row",
        );
        for c in 0..order {
            p(
                format!("F_{r}_{c}"),
                d.f[(r, c)],
                "-".into(),
                "model state transition matrix",
            );
        }
    }
}

impl DriveTable {
    /// The drive parameters of every strategy of `scenario`.
    ///
    /// # Errors
    /// A PFC tuning that cannot be designed.
    pub fn new(scenario: &CheckedScenario) -> Result<Self, ScenarioError> {
        let s = scenario.get();
        let te = s.simulation.sample_time_s;
        let mut parameters = Vec::new();
        for &strategy in Strategy::ALL {
            let controller = Controller::new(
                strategy,
                &s.tuning,
                &s.model,
                &s.plant,
                te,
                s.trajectory.start_m,
            )?;
            for term in strategy.descriptor().drive_terms {
                match *term {
                    DriveTerm::Value {
                        loop_name,
                        name,
                        row,
                        unit,
                        meaning,
                    } => {
                        let value = row
                            .number(s)
                            .or_else(|| row.flag(s).map(|on| if on { 1.0 } else { 0.0 }))
                            .unwrap_or(f64::NAN);
                        parameters.push(DriveParameter {
                            strategy,
                            loop_name,
                            name: name.to_owned(),
                            value,
                            unit: unit.to_owned(),
                            meaning: meaning.to_owned(),
                        });
                    }
                    DriveTerm::Pfc {
                        loop_name,
                        design,
                        units,
                    } => {
                        if let Some(d) = design.of(&controller.designs) {
                            push_pfc(&mut parameters, strategy, loop_name, d, units);
                        }
                    }
                }
            }
        }
        Ok(Self {
            sample_time_s: te,
            parameters,
        })
    }

    /// The table in `format`.
    #[must_use]
    pub fn render(&self, format: ExportFormat) -> String {
        match format {
            ExportFormat::Markdown => self.to_markdown(),
            ExportFormat::Csv => self.to_csv(),
            ExportFormat::C => self.to_c_header(),
        }
    }

    /// The table as Markdown.
    #[must_use]
    fn to_markdown(&self) -> String {
        let mut out = format!(
            "Drive parameters at Te = {} s. PFC law per sample: u(n) = k0 (c(n) - yP(n)) + sum_j v_j (c(n+h_j) - c(n)) - vx . xM(n); model xM(n+1) = F xM(n) + G u(n).\n\n",
            self.sample_time_s
        );
        out.push_str("| strategy | loop | parameter | value | unit | meaning |\n|---|---|---|---:|---|---|\n");
        for p in &self.parameters {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:.9e} | {} | {} |",
                p.strategy.key(),
                p.loop_name,
                p.name,
                p.value,
                p.unit,
                p.meaning
            );
        }
        out
    }

    /// The table as CSV with a header.
    #[must_use]
    fn to_csv(&self) -> String {
        let mut out = String::from("strategy,loop,parameter,value,unit,meaning\n");
        for p in &self.parameters {
            let _ = writeln!(
                out,
                "{},{},{},{:e},{},\"{}\"",
                p.strategy.key(),
                p.loop_name,
                p.name,
                p.value,
                p.unit,
                p.meaning
            );
        }
        out
    }

    /// The parameters as C constants (`static const double PFCWB_<STRATEGY>_<LOOP>_<NAME>`),
    /// a header that compiles as C99 and C++.
    #[must_use]
    fn to_c_header(&self) -> String {
        let mut out = String::from(
            "/* Drive parameters exported by pfc-workbench. SI units; see each comment. */\n#ifndef PFCWB_PARAMETERS_H\n#define PFCWB_PARAMETERS_H\n\n",
        );
        let _ = writeln!(
            out,
            "static const double PFCWB_SAMPLE_TIME_S = {:e};\n",
            self.sample_time_s
        );
        for p in &self.parameters {
            let name =
                format!("PFCWB_{}_{}_{}", p.strategy.key(), p.loop_name, p.name).to_uppercase();
            let _ = writeln!(
                out,
                "static const double {name} = {:.17e}; /* [{}] {} */",
                p.value, p.unit, p.meaning
            );
        }
        out.push_str("\n#endif /* PFCWB_PARAMETERS_H */\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn a_file_name_picks_the_format_by_its_extension() {
        for (name, format) in [
            ("drive.md", Some(ExportFormat::Markdown)),
            ("drive.csv", Some(ExportFormat::Csv)),
            ("drive.h", Some(ExportFormat::C)),
            ("DRIVE.H", Some(ExportFormat::C)),
            ("drive.txt", None),
            ("drive", None),
            ("drive.md.bak", None),
        ] {
            assert_eq!(ExportFormat::from_path(Path::new(name)), format, "{name}");
        }
        for format in ExportFormat::ALL {
            assert_eq!(
                ExportFormat::from_extension(format.extension()),
                Some(format),
                "{format:?} reads back from its extension"
            );
        }
    }
}
