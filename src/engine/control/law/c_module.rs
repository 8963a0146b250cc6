//! A control law as a self-contained C99 module: the law's compiled equations (the same rows the
//! simulation steps, [`Program`](super::compiled::Program)) written out as constant tables, with
//! the current clip and the anti-windup rules as [`ControlLaw::step_with`] applies them;
//! optionally the planner, the move's pieces of constant jerk evaluated as [`Trajectory`]
//! evaluates them. No dynamic allocation; from `<math.h>` only the macros `isfinite`, `signbit`
//! and `NAN`. The program that times it is `c_benchmark`'s.
//!
//! The generated `step` takes the measured motor position `y` \[m] and the law's reference
//! signals `w[k]` in the order of [`ControlLaw::references`] (each named in the header), and
//! returns the current to apply \[A]. The generated `references` fills `w` for sample `n` of the
//! planned move.
//!
//! In single precision the rows are evaluated relative to the measured position ([`translation`]:
//! the law does not depend on where the axis is), so that their large, cancelling coefficients
//! act on small numbers; in double precision exactly as the simulation evaluates them.

use std::fmt::Write as _;

use super::{ControlLaw, ReferenceSignal, Windup};
use crate::engine::control::filter::{FilterPlace, Sections};
use crate::engine::model::trajectory::Trajectory;

/// A generated C module: its header and its source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CModule {
    /// The C identifier prefix of everything it defines, e.g. `pfcwb_cascaded_pfc`.
    pub name: String,
    /// `name.h`.
    pub header: String,
    /// `name.c`.
    pub source: String,
}

/// The arithmetic of a generated module.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// `double` throughout: the simulation's own arithmetic.
    #[default]
    Double,
    /// `float` throughout, for drives whose processor has a single-precision FPU only; the
    /// constants rounded to the nearest `float`, the rows evaluated relative to the measured
    /// position.
    Single,
}

impl Precision {
    /// Both, in the order a front end offers them.
    pub const ALL: [Self; 2] = [Self::Double, Self::Single];

    /// The precision's name, as the command line takes it (`double`, `single`).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Double => "double",
            Self::Single => "single",
        }
    }

    /// What it is, in a few words.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Self::Double => "`double` throughout, the simulation's arithmetic",
            Self::Single => "`float` throughout, for a single-precision FPU",
        }
    }

    /// The C type.
    #[must_use]
    pub fn c_type(self) -> &'static str {
        match self {
            Self::Double => "double",
            Self::Single => "float",
        }
    }

    /// A number as C reads it back as exactly as this type holds it: 17 significant digits, or
    /// the nearest `float` with 9 and the `f` suffix.
    fn number(self, v: f64) -> String {
        match self {
            Self::Double if v == 0.0 => "0.0".to_owned(),
            Self::Double => format!("{v:.16e}"),
            Self::Single => {
                let f = v as f32;
                if f == 0.0 {
                    "0.0f".to_owned()
                } else {
                    format!("{f:.8e}f")
                }
            }
        }
    }
}

/// What a generated module holds besides the law.
#[derive(Clone, Copy, Debug, Default)]
pub struct CodegenOptions<'a> {
    /// Its arithmetic.
    pub precision: Precision,
    /// The planned move whose reference signals `NAME_references` computes; `None` leaves the
    /// set-points to the drive's own planner.
    pub planner: Option<&'a Trajectory>,
}

/// How the law's states and reference signals move when the whole axis moves by one metre (the
/// measured position, the set-points and the positions the law holds): `(states, references)`,
/// or `None` when no such motion leaves the command and the states' updates unchanged.
///
/// A law is unchanged by where the axis is when, with `y` and every set-point shifted by `d`
/// and each state `i` by `s_i·d`, the command is the same and each next state moves by `s_i·d`:
/// `C·s + D_y + D_w·s_w = 0` and `(A − I)·s + B_y + B_w·s_w = 0`, solved for `s` by least squares
/// and checked.
fn translation(law: &ControlLaw) -> Option<(Vec<f64>, Vec<f64>)> {
    let p = &law.program;
    let n = p.states;
    let shifted: Vec<f64> = law
        .references
        .iter()
        .map(|r| match r {
            ReferenceSignal::Position { .. } => 1.0,
            _ => 0.0,
        })
        .collect();
    let planner = dense_planner(law);
    let mut m = nalgebra::DMatrix::zeros(n + 1, n);
    let mut rhs = nalgebra::DVector::zeros(n + 1);
    for (e, row) in p.feedback.iter().enumerate() {
        for j in 0..n {
            m[(e, j)] = row[j] - if e == j + 1 { 1.0 } else { 0.0 };
        }
        let moved: f64 = row[n]
            + planner[e]
                .iter()
                .zip(&shifted)
                .map(|(c, s)| c * s)
                .sum::<f64>();
        rhs[e] = -moved;
        // Each equation scaled by its largest coefficient: the speed difference's `1/Te` and a
        // model's unit coefficients then weigh alike in the solve and in the check.
        let scale = row[..=n]
            .iter()
            .chain(&planner[e])
            .fold(0.0_f64, |a, v| a.max(v.abs()))
            .max(1.0);
        for j in 0..n {
            m[(e, j)] /= scale;
        }
        rhs[e] /= scale;
    }
    let solved = if n == 0 {
        nalgebra::DVector::zeros(0)
    } else {
        m.clone().svd(true, true).solve(&rhs, 1e-12).ok()?
    };
    // The solve leaves rounding where a state moves by exactly 0 or 1 (a position, an integral
    // of a speed): snapped to the whole number when that satisfies the equations as well.
    let snapped = solved.map(|v| {
        if (v - v.round()).abs() < 1e-6 {
            v.round()
        } else {
            v
        }
    });
    let fits = |s: &nalgebra::DVector<f64>| (&m * s - &rhs).amax() <= 1e-9;
    let states = if fits(&snapped) {
        snapped
    } else if fits(&solved) {
        solved
    } else {
        return None;
    };
    Some((states.iter().copied().collect(), shifted))
}

/// The planner's coefficients per equation and reference signal.
fn dense_planner(law: &ControlLaw) -> Vec<Vec<f64>> {
    let p = &law.program;
    let mut planner = vec![vec![0.0; law.references.len()]; p.states + 1];
    let mut start = 0;
    for (e, &count) in p.planner_counts.iter().enumerate() {
        for t in &p.planner[start..start + count] {
            planner[e][t.value] = t.coef;
        }
        start += count;
    }
    planner
}

/// What reference signal `k` is, for the header's comment.
fn describe(signal: ReferenceSignal) -> String {
    match signal {
        ReferenceSignal::Position { ahead_samples } => {
            format!("set-point c(n+{ahead_samples}) [m], held at its last value past the move")
        }
        ReferenceSignal::Velocity => "planner speed at n [m/s]".to_owned(),
        ReferenceSignal::Acceleration => "planner acceleration at n [m/s^2]".to_owned(),
        ReferenceSignal::Jerk => "planner jerk at n [m/s^3]".to_owned(),
    }
}

/// `text`'s lines as the lines of a C block comment.
fn comment_lines(text: &str) -> String {
    text.lines().map(|l| format!(" * {l}\n")).collect()
}

/// One module being written: its name, its arithmetic and the law's sizes.
pub(super) struct Writer<'a> {
    pub(super) law: &'a ControlLaw,
    pub(super) name: &'a str,
    pub(super) precision: Precision,
    pub(super) planner: Option<&'a Trajectory>,
}

impl Writer<'_> {
    /// In single precision, how the law moves with the axis (see [`translation`]), for the rows
    /// to be evaluated relative to the measured position; in double precision the rows are
    /// evaluated as the simulation evaluates them.
    fn shift(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        match self.precision {
            Precision::Double => None,
            Precision::Single => translation(self.law),
        }
    }

    pub(super) fn real(&self) -> String {
        format!("{}_real", self.name)
    }

    fn number(&self, v: f64) -> String {
        self.precision.number(v)
    }

    /// Controller states.
    fn states(&self) -> usize {
        self.law.program.states
    }

    /// The law's filters that have sections: where each is and its sections.
    fn filters(&self) -> impl Iterator<Item = (FilterPlace, &Sections)> {
        let f = &self.law.filters;
        [
            (FilterPlace::SpeedFeedback, &f.speed),
            (FilterPlace::CurrentSetpoint, &f.current),
        ]
        .into_iter()
        .filter(|(_, sections)| !sections.is_empty())
    }

    /// The values `v[]`: the states, `y`, the applied current and, with speed filters, the
    /// filtered speed (as the compiled rows hold them).
    fn width(&self) -> usize {
        self.states() + 2 + usize::from(!self.law.filters.speed.is_empty())
    }

    /// Where the applied current sits in `v[]`.
    fn applied_slot(&self) -> usize {
        self.states() + 1
    }

    /// Reference signals.
    fn references(&self) -> usize {
        self.law.references.len()
    }

    /// The size of `w[]` (at least 1: C has no empty arrays).
    pub(super) fn w_size(&self) -> usize {
        self.references().max(1)
    }
}

impl ControlLaw {
    /// The law as a C99 module named `name` (a C identifier), `comment` (the scenario that
    /// produced it, its strategy) at the top of both files.
    #[must_use]
    pub fn c_module(&self, name: &str, comment: &str, options: &CodegenOptions<'_>) -> CModule {
        let w = Writer {
            law: self,
            name,
            precision: options.precision,
            planner: options.planner,
        };
        CModule {
            name: name.to_owned(),
            header: w.header(comment),
            source: w.source(comment),
        }
    }
}

impl Writer<'_> {
    fn header(&self, comment: &str) -> String {
        let (law, name, real) = (self.law, self.name, self.real());
        let upper = name.to_ascii_uppercase();
        let mut h = format!(
            "/* {name}.h: generated by PFC Workbench; do not edit.\n *\n{} *\n * Arithmetic: {}. \
             Sample time Te = {} s; the current is clipped to +/-{} A.\n *\n * Call {name}_init \
             once at rest, then {name}_step once per control period with the\n * measured motor \
             position y [m] and the reference signals w[]:\n",
            comment_lines(comment),
            self.precision.c_type(),
            law.sample_time_s,
            law.current_limit_a,
        );
        for (k, r) in law.references.iter().enumerate() {
            let _ = writeln!(h, " *   w[{k}]: {}", describe(*r));
        }
        h.push_str(" * It returns the current to apply [A].\n");
        if self.planner.is_some() {
            let _ = writeln!(
                h,
                " *\n * {name}_references(n, w) fills w[] for sample n (time n*Te) of the planned \
                 move,\n * n = 0 at the start of the move (the sample of {name}_init)."
            );
        }
        h.push_str(" *\n * States:\n");
        for (i, n) in law.state_names.iter().take(self.states()).enumerate() {
            let _ = writeln!(h, " *   x[{i}]: {n}");
        }
        for (place, sections) in self.filters() {
            let place = place.label();
            let _ = writeln!(
                h,
                " *\n * {} second-order section(s) on the {place}, in series, each\n                  *   y = b0*x + z0; z0 = b1*x - a1*y + z1; z1 = b2*x - a2*y;",
                sections.as_slice().len()
            );
        }
        let _ = write!(
            h,
            " */\n#ifndef {upper}_H\n#define {upper}_H\n\n\
             /* The module's arithmetic. */\ntypedef {c_type} {real};\n\n\
             /* Number of controller states and of reference signals. */\n\
             #define {upper}_STATES {n}\n#define {upper}_REFERENCES {nw}\n\
             /* The control period Te [s]. */\n#define {upper}_SAMPLE_TIME_S {te}\n",
            c_type = self.precision.c_type(),
            n = self.states(),
            nw = self.references(),
            te = self.number(law.sample_time_s),
        );
        if let Some(t) = self.planner {
            let _ = write!(
                h,
                "/* The planned move: from [m], to [m], its duration [s]. */\n\
                 #define {upper}_MOVE_START_M {}\n#define {upper}_MOVE_TARGET_M {}\n\
                 #define {upper}_MOVE_DURATION_S {}\n",
                self.number(t.start_m()),
                self.number(t.target_m()),
                self.number(t.duration_s()),
            );
        }
        let mut filter_states = String::new();
        if !law.filters.speed.is_empty() {
            let _ = write!(
                filter_states,
                "    /* The speed filters: the previous measured position [m], each section's \
                 z0, z1. */\n    {real} previous_m;\n    {real} speed[{}][2];\n",
                law.filters.speed.as_slice().len()
            );
        }
        if !law.filters.current.is_empty() {
            let _ = write!(
                filter_states,
                "    /* The current filters: each section's z0, z1. */\n    {real} current[{}][2];\n",
                law.filters.current.as_slice().len()
            );
        }
        let _ = write!(
            h,
            "\n/* The law's running state: the states, the measured position and the last applied\n   \
             current{}. */\ntypedef struct {{\n    {real} v[{width}];\n\
             {filter_states}}} {name}_state;\n\n\
             /* From rest, the first measured position being y0_m [m]. */\n\
             void {name}_init({name}_state *s, {real} y0_m);\n\n\
             /* One control period: the current to apply [A]. */\n\
             {real} {name}_step({name}_state *s, {real} y_m, const {real} w[{nwa}]);\n",
            if law.filters.speed.is_empty() {
                ""
            } else {
                ", then the filtered speed"
            },
            width = self.width(),
            nwa = self.w_size(),
        );
        if self.planner.is_some() {
            let _ = write!(
                h,
                "\n/* The reference signals w[] of sample n of the planned move. */\n\
                 void {name}_references(unsigned long n, {real} w[{}]);\n",
                self.w_size()
            );
        }
        h.push_str("\n#endif\n");
        h
    }

    fn source(&self, comment: &str) -> String {
        let (p, name, real) = (&self.law.program, self.name, self.real());
        let n = self.states();
        let mut c = format!(
            "/* {name}.c: generated by PFC Workbench; do not edit.\n{} */\n\
             #include <math.h>\n#include \"{name}.h\"\n\n",
            comment_lines(comment),
        );
        // The feedback rows over v[], equation 0 the command, 1 + i state i.
        let _ = writeln!(
            c,
            "static const {real} FEEDBACK[{}][{}] = {{",
            n + 1,
            self.width()
        );
        for row in &p.feedback {
            let cells: Vec<String> = row[..self.width()]
                .iter()
                .map(|&v| self.number(v))
                .collect();
            let _ = writeln!(c, "    {{{}}},", cells.join(", "));
        }
        c.push_str("};\n\n");
        let planner = dense_planner(self.law);
        let _ = writeln!(
            c,
            "static const {real} PLANNER[{}][{}] = {{",
            n + 1,
            self.w_size()
        );
        for row in &planner {
            let cells: Vec<String> = if row.is_empty() {
                vec![self.number(0.0)]
            } else {
                row.iter().map(|&v| self.number(v)).collect()
            };
            let _ = writeln!(c, "    {{{}}},", cells.join(", "));
        }
        c.push_str("};\n\n");
        for (place, sections) in self.filters() {
            let table = match place {
                FilterPlace::SpeedFeedback => "SPEED_FILTER",
                FilterPlace::CurrentSetpoint => "CURRENT_FILTER",
            };
            let place = place.label();
            let _ = writeln!(
                c,
                "/* The {place} filters: b0, b1, b2, a1, a2 of each section. */\n\
                 static const {real} {table}[{}][5] = {{",
                sections.as_slice().len()
            );
            for q in sections.as_slice() {
                let cells: Vec<String> = q.b.iter().chain(&q.a).map(|&v| self.number(v)).collect();
                let _ = writeln!(c, "    {{{}}},", cells.join(", "));
            }
            c.push_str("};\n\n");
        }
        self.functions(&mut c);
        if let Some(trajectory) = self.planner {
            self.planner_functions(&mut c, trajectory);
        }
        c
    }

    fn functions(&self, c: &mut String) {
        let real = self.real();
        let (nw, nwa) = (self.references(), self.w_size());
        let zero = self.number(0.0);
        let _ = write!(
            c,
            "/* Row e of FEEDBACK against the values, plus the planner's part of equation e. */\n\
             static {real} equation(int e, const {real} v[{w}], const {real} w[{nwa}]) {{\n    \
             {real} sum = {zero};\n    {real} plan = {zero};\n    int k;\n    \
             for (k = 0; k < {w}; ++k) {{\n        sum += FEEDBACK[e][k] * v[k];\n    }}\n    \
             for (k = 0; k < {nw}; ++k) {{\n        plan += PLANNER[e][k] * w[k];\n    }}\n    \
             return sum + plan;\n}}\n\n",
            w = self.width(),
        );
        if self.filters().next().is_some() {
            let _ = write!(
                c,
                "/* x through `count` second-order sections in series (transposed direct form \
                 II). */\n\
                 static {real} sections(const {real} f[][5], int count, {real} z[][2], {real} x) {{\n    \
                 int k;\n    for (k = 0; k < count; ++k) {{\n        \
                 {real} y = f[k][0] * x + z[k][0];\n        \
                 z[k][0] = f[k][1] * x - f[k][3] * y + z[k][1];\n        \
                 z[k][1] = f[k][2] * x - f[k][4] * y;\n        x = y;\n    }}\n    return x;\n}}\n\n"
            );
        }
        self.init(c);
        self.step(c);
    }

    /// `<name>_init`: the states at rest, the previous position the first reading.
    fn init(&self, c: &mut String) {
        let (law, name, real) = (self.law, self.name, self.real());
        let n = self.states();
        let zero = self.number(0.0);
        let _ = writeln!(c, "void {name}_init({name}_state *s, {real} y0_m) {{");
        if law.previous_position_states.is_empty() {
            c.push_str("    (void)y0_m;\n");
        }
        for (i, x0) in law.initial_state.iter().take(n).enumerate() {
            let value = if law.previous_position_states.contains(&i) {
                "y0_m".to_owned()
            } else {
                self.number(*x0)
            };
            let _ = writeln!(c, "    s->v[{i}] = {value};");
        }
        for i in n..self.width() {
            let _ = writeln!(c, "    s->v[{i}] = {zero};");
        }
        if !law.filters.speed.is_empty() {
            let _ = writeln!(c, "    s->previous_m = y0_m;");
        }
        for (place, sections) in [
            ("speed", &law.filters.speed),
            ("current", &law.filters.current),
        ] {
            for k in 0..sections.as_slice().len() {
                let _ = writeln!(
                    c,
                    "    s->{place}[{k}][0] = {zero};\n    s->{place}[{k}][1] = {zero};"
                );
            }
        }
        c.push_str("}\n\n");
    }

    /// `<name>_step`: one control period, as [`ControlLaw::step_with`] computes it.
    fn step(&self, c: &mut String) {
        let (law, name, real) = (self.law, self.name, self.real());
        let (n, nw, nwa) = (self.states(), self.references(), self.w_size());
        let zero = self.number(0.0);
        let limit = self.number(law.current_limit_a);
        let shift = self.shift();
        if let Some((states, references)) = &shift {
            let list = |v: &[f64]| {
                let cells: Vec<String> = v.iter().map(|&x| self.number(x)).collect();
                if cells.is_empty() {
                    self.number(0.0)
                } else {
                    cells.join(", ")
                }
            };
            let _ = write!(
                c,
                "/* How each state and reference signal moves with the axis [m/m]: the rows are \
                 evaluated\n   relative to the measured position, where their large, cancelling \
                 coefficients act on\n   small numbers. */\n\
                 static const {real} STATE_SHIFT[{nn}] = {{{}}};\n\
                 static const {real} REFERENCE_SHIFT[{nwa}] = {{{}}};\n\n",
                list(states),
                list(references),
                nn = n.max(1),
            );
        }
        let (values, signals) = if shift.is_some() {
            ("rel", "wr")
        } else {
            ("s->v", "w")
        };
        let _ = write!(
            c,
            "{real} {name}_step({name}_state *s, {real} y_m, const {real} w[{nwa}]) {{\n    \
             {real} next[{nn}];\n    {real} command;\n    {real} applied;\n    int i;\n",
            nn = n.max(1),
        );
        if shift.is_some() {
            let _ = write!(
                c,
                "    {real} rel[{w}];\n    {real} wr[{nwa}];\n    \
                 for (i = 0; i < {n}; ++i) {{\n        rel[i] = s->v[i] - STATE_SHIFT[i] * y_m;\n    }}\n    \
                 rel[{n}] = {zero};\n    rel[{applied}] = s->v[{applied}];\n    wr[0] = {zero};\n    \
                 for (i = 0; i < {nw}; ++i) {{\n        wr[i] = w[i] - REFERENCE_SHIFT[i] * y_m;\n    }}\n",
                w = self.width(),
                applied = self.applied_slot(),
            );
        }
        let moved_back = if shift.is_some() {
            " + STATE_SHIFT[i] * y_m"
        } else {
            ""
        };
        let _ = writeln!(c, "    s->v[{n}] = y_m;");
        if !law.filters.speed.is_empty() {
            let _ = write!(
                c,
                "    s->v[{vf}] = sections(SPEED_FILTER, {count}, s->speed, (y_m - s->previous_m) / {te});\n    \
                 s->previous_m = y_m;\n",
                vf = n + 2,
                count = law.filters.speed.as_slice().len(),
                te = self.number(law.sample_time_s),
            );
            if shift.is_some() {
                let _ = writeln!(c, "    rel[{vf}] = s->v[{vf}];", vf = n + 2);
            }
        }
        let _ = writeln!(c, "    command = equation(0, {values}, {signals});");
        if !law.filters.current.is_empty() {
            let _ = writeln!(
                c,
                "    command = sections(CURRENT_FILTER, {}, s->current, command);",
                law.filters.current.as_slice().len()
            );
        }
        let _ = write!(
            c,
            "    \
             /* A command that is no longer a number is not clipped to a plausible current. */\n    \
             if (!isfinite(command)) {{\n        applied = NAN;\n    }} else if (command > {limit}) {{\n        \
             applied = {limit};\n    }} else if (command < -{limit}) {{\n        applied = -{limit};\n    \
             }} else {{\n        applied = command;\n    }}\n    s->v[{}] = applied;\n",
            self.applied_slot(),
        );
        if shift.is_some() {
            let _ = writeln!(c, "    rel[{}] = applied;", self.applied_slot());
        }
        let _ = write!(
            c,
            "    for (i = 0; i < {n}; ++i) {{\n        \
             next[i] = equation(1 + i, {values}, {signals}){moved_back};\n    }}\n",
        );
        self.windup(c);
        let _ = write!(
            c,
            "    for (i = 0; i < {n}; ++i) {{\n        s->v[i] = next[i];\n    }}\n    \
             return applied;\n}}\n"
        );
    }

    /// The integrals' anti-windup rules, as [`ControlLaw::step_with`] applies them.
    fn windup(&self, c: &mut String) {
        if self.law.integrators.is_empty() {
            return;
        }
        c.push_str("    if (applied != command) {\n");
        for integrator in &self.law.integrators {
            let i = integrator.state;
            match integrator.rule {
                Windup::WhileClipped => {
                    let _ = writeln!(
                        c,
                        "        /* x[{i}] holds while the current is clipped. */\n        \
                         next[{i}] = s->v[{i}];"
                    );
                }
                Windup::SameSignAsCommand => {
                    let _ = writeln!(
                        c,
                        "        /* x[{i}] holds while its increment would deepen the saturation. */\n        \
                         if ((signbit(next[{i}] - s->v[{i}]) != 0) == (signbit(command) != 0)) {{\n            \
                         next[{i}] = s->v[{i}];\n        }}"
                    );
                }
            }
        }
        c.push_str("    }\n");
    }

    /// The planner: the move's pieces as a table, the set-point at a time, the law's reference
    /// signals at a sample.
    fn planner_functions(&self, c: &mut String, trajectory: &Trajectory) {
        let (name, real) = (self.name, self.real());
        let upper = name.to_ascii_uppercase();
        let pieces: Vec<_> = trajectory.polynomial_pieces().collect();
        let num = |v| self.number(v);
        let _ = write!(
            c,
            "\n/* The planned move: from {upper}_MOVE_DURATION_S on, at rest on the target. */\n\
             static void setpoint({real} t_s, {real} at[4]) {{\n"
        );
        if pieces.is_empty() {
            let _ = write!(
                c,
                "    (void)t_s;\n    at[0] = {upper}_MOVE_TARGET_M;\n    at[1] = {z};\n    \
                 at[2] = {z};\n    at[3] = {z};\n}}\n",
                z = num(0.0)
            );
        } else {
            let _ = writeln!(
                c,
                "    /* Pieces of constant jerk: start [s], position [m], speed [m/s],\n       \
                 acceleration [m/s^2] at the start, jerk [m/s^3]. */\n    \
                 static const {real} PIECES[{}][5] = {{",
                pieces.len()
            );
            for p in &pieces {
                let _ = writeln!(
                    c,
                    "        {{{}, {}, {}, {}, {}}},",
                    num(p.start_s),
                    num(p.position_m),
                    num(p.velocity_m_per_s),
                    num(p.acceleration_m_per_s2),
                    num(p.jerk_m_per_s3)
                );
            }
            let _ = write!(
                c,
                "    }};\n    int k = {last};\n    {real} tau;\n    \
                 if (t_s >= {upper}_MOVE_DURATION_S) {{\n        at[0] = {upper}_MOVE_TARGET_M;\n        \
                 at[1] = {z};\n        at[2] = {z};\n        at[3] = {z};\n        return;\n    }}\n    \
                 while (k > 0 && PIECES[k][0] > t_s) {{\n        --k;\n    }}\n    \
                 tau = t_s - PIECES[k][0];\n    \
                 at[0] = PIECES[k][1] + tau * (PIECES[k][2] + tau * (PIECES[k][3] / {two} + tau * PIECES[k][4] / {six}));\n    \
                 at[1] = PIECES[k][2] + tau * (PIECES[k][3] + tau * PIECES[k][4] / {two});\n    \
                 at[2] = PIECES[k][3] + tau * PIECES[k][4];\n    at[3] = PIECES[k][4];\n}}\n",
                last = pieces.len() - 1,
                z = num(0.0),
                two = num(2.0),
                six = num(6.0),
            );
        }
        let _ = write!(
            c,
            "\nvoid {name}_references(unsigned long n, {real} w[{}]) {{\n    {real} at[4];\n",
            self.w_size()
        );
        if self.law.references.is_empty() {
            c.push_str("    (void)n;\n    (void)at;\n    w[0] = 0;\n");
        }
        for (k, r) in self.law.references.iter().enumerate() {
            let (ahead, slot) = match r {
                ReferenceSignal::Position { ahead_samples } => (*ahead_samples, 0),
                ReferenceSignal::Velocity => (0, 1),
                ReferenceSignal::Acceleration => (0, 2),
                ReferenceSignal::Jerk => (0, 3),
            };
            let _ = writeln!(
                c,
                "    setpoint(({real})(n + {ahead}UL) * {upper}_SAMPLE_TIME_S, at);\n    \
                 w[{k}] = at[{slot}];"
            );
        }
        c.push_str("}\n");
    }
}
