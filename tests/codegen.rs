//! Each strategy's control law and the scenario's planner as generated C (issue 14): the modules
//! compile without a warning under `-std=c99 -Wall -Wextra -pedantic`; the C planner gives the
//! engine's reference signals; driven with the inputs the engine's own law was given in its
//! closed-loop run (the measured motor position, encoder rounding and noise included) the C law
//! returns the engine's current at every sample; and the C law closing the loop around the
//! engine's plant gives the run `simulate` gives: the same currents, the same metrics. For every
//! preset, both profiles and the four strategies, and for 200 scenarios drawn from the schema.
//! Single precision within its stated bound; the benchmark program and the interrupt example of
//! `docs/controller-code.md` build and run.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

use pfc_workbench::engine::control::law::{ControlLaw, LawState, Precision};
use pfc_workbench::engine::control::pfc::SetpointHandling;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::export::codegen::{
    CodeOptions, controller_code, controller_module, write_code, write_module,
};
use pfc_workbench::engine::model::disturbance::DisturbanceKind;
use pfc_workbench::engine::model::shaper::ShaperKind;
use pfc_workbench::engine::model::trajectory::{Profile, SampledReference};
use pfc_workbench::engine::run::metrics::{METRICS, Metrics};
use pfc_workbench::engine::run::sim::{ExternalLaw, Loop, SimResult};
use pfc_workbench::engine::scenario::simulate::simulate_strategy_external;
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario, presets, simulate_strategy};
use proptest::strategy::{Strategy as _, ValueTree as _};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rayon::prelude::*;

#[path = "common/allowed.rs"]
mod allowed;
#[path = "common/strict_cc.rs"]
mod strict_cc;

use strict_cc::strict_cc;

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
struct Compiled {
    _dir: tempfile::TempDir,
    exe: PathBuf,
    /// The modules' strategies and precisions, in the driver's order.
    modules: Vec<(Strategy, Precision)>,
}

impl Compiled {
    /// Generates the modules of `checked` for `modules` (with the planner) and compiles them.
    fn new(checked: &CheckedScenario, modules: &[(Strategy, Precision)]) -> Self {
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

    fn module(&self, strategy: Strategy, precision: Precision) -> usize {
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
fn recorded(checked: &CheckedScenario, strategy: Strategy) -> (SimResult, String) {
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
fn gap(a: &[f64], b: &[f64]) -> f64 {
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
struct Proof {
    /// Planner signals' largest difference from the engine's, relative to each signal's peak.
    planner: f64,
    /// Currents replayed on the engine's inputs, largest difference relative to the peak.
    replay: f64,
    /// Currents of the C law closing the loop, largest difference relative to the peak (if it
    /// closed the loop).
    closed_loop: Option<f64>,
    /// The closed loop's metrics against `simulate`'s (if it closed the loop).
    metrics: Option<Result<(), String>>,
    /// The engine's run.
    run: SimResult,
}

/// Proves `strategy`'s double-precision module of `compiled` against the engine on `checked`,
/// the C law closing the loop too if `closing`; `None` when the engine refuses the strategy's
/// tuning.
fn prove(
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
fn replayed(compiled: &Compiled, m: usize, commands: &str) -> Vec<f64> {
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

fn preset_files() -> Vec<Scenario> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut out: Vec<Scenario> = std::fs::read_dir(dir)
        .expect("presets/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "ron").then(|| {
                let text = std::fs::read_to_string(&path).expect("readable");
                Scenario::from_ron(&text)
                    .expect("a preset parses")
                    .get()
                    .clone()
            })
        })
        .collect();
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

/// Every strategy in double precision.
fn all_modules() -> Vec<(Strategy, Precision)> {
    Strategy::ALL
        .iter()
        .map(|&s| (s, Precision::Double))
        .collect()
}

/// Asserts `proof` within the double-precision bounds.
fn assert_proven(proof: &Proof, what: &str) {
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

#[test]
fn every_preset_in_c_replays_the_engines_currents_and_closes_the_loop_to_its_metrics() {
    let cases: Vec<(Scenario, Profile)> = preset_files()
        .into_iter()
        .flat_map(|p| {
            [Profile::BangBangAcceleration, Profile::BangBangJerk].map(|f| (p.clone(), f))
        })
        .collect();
    cases.par_iter().for_each(|(preset, profile)| {
        let mut s = preset.clone();
        s.trajectory.profile = *profile;
        let checked = s.check().expect("a preset checks");
        let compiled = Compiled::new(&checked, &all_modules());
        for &strategy in Strategy::ALL {
            let proof = prove(&compiled, &checked, strategy, true).expect("a preset runs");
            assert_proven(
                &proof,
                &format!("{}, {profile:?}, {strategy:?}", preset.name),
            );
        }
    });
}

#[test]
fn in_single_precision_the_c_law_stays_within_its_stated_bound_of_the_engines_current() {
    let mut worst = (0.0_f64, String::new());
    for preset in preset_files() {
        for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
            let mut s = preset.clone();
            s.trajectory.profile = profile;
            let checked = s.check().expect("a preset checks");
            let modules: Vec<_> = Strategy::ALL
                .iter()
                .map(|&s| (s, Precision::Single))
                .collect();
            let compiled = Compiled::new(&checked, &modules);
            for &strategy in Strategy::ALL {
                let (engine, commands) = recorded(&checked, strategy);
                let m = compiled.module(strategy, Precision::Single);
                let error = gap(&replayed(&compiled, m, &commands), &engine.traces.current_a);
                eprintln!("{}, {profile:?}, {strategy:?}: {error:e}", preset.name);
                if error > worst.0 {
                    worst = (error, format!("{}, {profile:?}, {strategy:?}", preset.name));
                }
            }
        }
    }
    eprintln!("worst: {worst:?}");
    assert!(worst.0 <= SINGLE_PRECISION_BOUND, "{worst:?}");
}

#[test]
fn integral_action_clipping_polynomial_set_points_and_a_disturbance_are_the_engines_too() {
    // A current limit the moves reach (the anti-windup rules act), integral action in every PFC
    // loop, the polynomial set-point handling, an encoder, a lagging current loop and a force
    // step with encoder noise.
    let mut s = presets::default_scenario();
    s.plant.current_limit_a = 9.0;
    s.plant.encoder_resolution_m = Some(1e-6);
    s.plant.current_loop_bandwidth_hz = Some(800.0);
    s.tuning.industrial.kp_per_s = 20.0;
    s.tuning.pfc.integral_gain = 5.0;
    s.tuning.cascaded.speed.integral_gain = 10.0;
    s.tuning.cascaded.position.integral_gain = 2.0;
    s.tuning.composite.speed.integral_gain = 10.0;
    s.tuning.pfc.setpoint = SetpointHandling::Polynomial(2);
    s.disturbance.kind = DisturbanceKind::ForceStep;
    s.disturbance.encoder_noise_m = Some(2e-6);
    let checked = s.check().expect("checks");
    let compiled = Compiled::new(&checked, &all_modules());
    for &strategy in Strategy::ALL {
        let proof = prove(&compiled, &checked, strategy, true).expect("it runs");
        assert!(
            proof.run.metrics.time_at_current_limit_s > 0.0,
            "{strategy:?}: the clip acts"
        );
        assert_proven(&proof, &format!("{strategy:?}"));
    }
}

#[test]
fn drive_filters_in_every_loop_are_the_engines_in_c_clipped_or_not() {
    use pfc_workbench::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};
    use pfc_workbench::engine::control::pfc::ModelAlignment;
    // Four sections in each speed loop (two on the speed feedback, two on the current
    // set-point), the global PFC's realigned speed filtered too, a limit the moves reach.
    let four = vec![
        DriveFilter {
            place: FilterPlace::SpeedFeedback,
            filter: FilterConfig::LowPass {
                frequency_hz: 250.0,
                damping_ratio: 0.6,
            },
        },
        DriveFilter {
            place: FilterPlace::CurrentSetpoint,
            filter: FilterConfig::Notch {
                frequency_hz: 40.0,
                depth: 0.1,
                width_hz: 25.0,
            },
        },
        DriveFilter {
            place: FilterPlace::SpeedFeedback,
            filter: FilterConfig::Biquad {
                numerator_hz: 90.0,
                numerator_damping: 0.1,
                denominator_hz: 120.0,
                denominator_damping: 0.5,
            },
        },
        DriveFilter {
            place: FilterPlace::CurrentSetpoint,
            filter: FilterConfig::LowPass {
                frequency_hz: 400.0,
                damping_ratio: 0.7,
            },
        },
    ];
    for limit_a in [1e3, 9.0] {
        let mut s = presets::default_scenario();
        s.plant.current_limit_a = limit_a;
        s.plant.encoder_resolution_m = Some(1e-6);
        s.tuning.pfc.model = ModelAlignment::VelocityRealigned;
        for &strategy in Strategy::ALL {
            *s.tuning.filters.of_mut(strategy) = four.clone();
        }
        let checked = s.check().expect("checks");
        let modules: Vec<_> = Strategy::ALL
            .iter()
            .flat_map(|&s| Precision::ALL.map(|p| (s, p)))
            .collect();
        let compiled = Compiled::new(&checked, &modules);
        for &strategy in Strategy::ALL {
            let proof = prove(&compiled, &checked, strategy, true).expect("it runs");
            assert_eq!(
                proof.run.metrics.time_at_current_limit_s > 0.0,
                limit_a < 100.0,
                "{strategy:?}: the clip acts at {limit_a} A only"
            );
            assert_proven(&proof, &format!("{strategy:?}, limit {limit_a} A"));
            let (engine, commands) = recorded(&checked, strategy);
            let m = compiled.module(strategy, Precision::Single);
            let error = gap(&replayed(&compiled, m, &commands), &engine.traces.current_a);
            assert!(
                error <= SINGLE_PRECISION_BOUND,
                "{strategy:?}, limit {limit_a} A: single precision {error:e}"
            );
        }
    }
}

/// The single-precision module's largest current difference from the engine's, relative to the
/// run's peak current, over the presets (`docs/controller-code.md` states it: measured 0.13 % for
/// cascaded PFC, 0.093 % industrial, 0.035 % composite, 0.003 % global PFC; 1.69 % for the
/// industrial cascade with the rows evaluated as written, not relative to the measured position).
const SINGLE_PRECISION_BOUND: f64 = 0.002;

/// How many allowed scenarios the random proof runs.
const DRAWN_SCENARIOS: usize = 200;
/// The longest run of a drawn scenario it keeps: each sample of the closed loop is a round trip
/// to the driver (some 10 µs), so a 500,000-sample run would take seconds per strategy.
const MOST_SAMPLES: usize = 40_000;
/// Every this many drawn scenarios the C law closes the loop too (the others replay the
/// engine's inputs only): the round trips make the closed loop the test's cost.
const CLOSING_EVERY: usize = 4;

/// `count` allowed scenarios drawn from the schema (deterministically: the same on every
/// machine), each with a disturbance kind and an input shaper (or none) in turn, none longer
/// than [`MOST_SAMPLES`].
fn drawn(count: usize) -> Vec<(allowed::Case, CheckedScenario)> {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let generator = allowed::case();
    let mut out = Vec::new();
    let mut draws = 0;
    while out.len() < count && draws < 50 * count {
        draws += 1;
        let case = generator.new_tree(&mut runner).expect("a case").current();
        let mut s = allowed::scenario(&case);
        s.disturbance.kind = DisturbanceKind::ALL[draws % DisturbanceKind::ALL.len()];
        // Each input shaper in turn, and none (the draw leaves the move unshaped).
        let shapers = ShaperKind::ALL.len() + 1;
        s.trajectory.shaper = ShaperKind::ALL
            .get((draws / DisturbanceKind::ALL.len()) % shapers)
            .copied();
        // Too long to keep traces: refused, nothing to generate code for.
        let Ok(checked) = s.check() else { continue };
        // A PFC whose base functions cannot be fitted at its points: refused when designed,
        // naming the field, so no law to generate (the property tests cover the refusal).
        if Strategy::ALL
            .iter()
            .any(|&strategy| checked.controller(strategy).is_err())
        {
            continue;
        }
        if checked.samples(&checked.trajectory()) <= MOST_SAMPLES {
            out.push((case, checked));
        }
    }
    out
}

/// What the drawn scenarios exercised, counted over the strategies run.
#[derive(Debug, Default)]
struct Coverage {
    runs: usize,
    closed_loops: usize,
    refused: usize,
    encoder: usize,
    current_loop_lag: usize,
    clipped: usize,
    integral: usize,
    polynomial: usize,
    disturbed: usize,
    shaped: usize,
    noise: usize,
    diverged: usize,
    profiles: [usize; 3],
}

impl Coverage {
    fn add(&mut self, checked: &CheckedScenario, proof: Option<&Proof>) {
        let Some(proof) = proof else {
            self.refused += 1;
            return;
        };
        let s = checked.get();
        let t = &s.tuning;
        let count = |flag: bool| usize::from(flag);
        self.runs += 1;
        self.closed_loops += count(proof.closed_loop.is_some());
        self.encoder += count(s.plant.encoder_resolution_m.is_some());
        self.current_loop_lag += count(s.plant.current_loop_bandwidth_hz.is_some());
        self.clipped += count(proof.run.metrics.time_at_current_limit_s > 0.0);
        self.integral += count(
            [
                t.pfc.integral_gain,
                t.cascaded.speed.integral_gain,
                t.cascaded.position.integral_gain,
                t.composite.speed.integral_gain,
            ]
            .iter()
            .any(|&g| g > 0.0),
        );
        self.polynomial += count(
            [
                t.pfc.setpoint,
                t.cascaded.speed.setpoint,
                t.cascaded.position.setpoint,
                t.composite.speed.setpoint,
            ]
            .iter()
            .any(|&h| h != SetpointHandling::Exact),
        );
        self.disturbed += count(s.disturbance.kind != DisturbanceKind::Off);
        self.shaped +=
            count(s.trajectory.shaper.is_some() && s.trajectory.profile != Profile::Step);
        self.noise += count(s.disturbance.encoder_noise_m.is_some());
        self.diverged += count(proof.run.metrics.diverged_at_s.is_some());
        if let Some(i) = Profile::ALL.iter().position(|&p| p == s.trajectory.profile) {
            self.profiles[i] += 1;
        }
    }
}

#[test]
fn two_hundred_allowed_scenarios_in_c_are_the_engines_runs() {
    let cases = drawn(DRAWN_SCENARIOS);
    assert_eq!(
        cases.len(),
        DRAWN_SCENARIOS,
        "enough allowed scenarios drawn"
    );
    let proven: Vec<(usize, Strategy, Option<Proof>)> = cases
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, (_, checked))| {
            let compiled = Compiled::new(checked, &all_modules());
            Strategy::ALL
                .iter()
                .map(|&strategy| {
                    let closing = i % CLOSING_EVERY == 0;
                    (i, strategy, prove(&compiled, checked, strategy, closing))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut coverage = Coverage::default();
    for (i, strategy, proof) in &proven {
        let (case, checked) = &cases[*i];
        coverage.add(checked, proof.as_ref());
        if let Some(proof) = proof {
            assert_proven(
                proof,
                &format!("drawn scenario {i}, {strategy:?}: {case:?}"),
            );
        }
    }
    eprintln!("{coverage:?}");
    let c = &coverage;
    for (what, n) in [
        ("runs", c.runs),
        ("closing the loop", c.closed_loops),
        ("with an encoder", c.encoder),
        ("with a current-loop lag", c.current_loop_lag),
        ("at the current limit", c.clipped),
        ("with integral action", c.integral),
        ("with polynomial set-points", c.polynomial),
        ("disturbed", c.disturbed),
        ("with an input shaper", c.shaped),
        ("with encoder noise", c.noise),
        ("bang-bang acceleration", c.profiles[0]),
        ("bang-bang jerk", c.profiles[1]),
    ] {
        assert!(n >= 20, "{n} runs {what}: the draw covers too little");
    }
}

#[test]
fn the_generated_benchmark_builds_runs_and_reports_the_cost_of_a_step() {
    // Timing is not asserted (docs/controller-code.md states what it measured); the program
    // must build without a warning, run every step of the move and print a finite cost per call.
    let checked = presets::default_scenario().check().expect("checks");
    let dir = tempfile::tempdir().expect("a temporary directory");
    for &strategy in Strategy::ALL {
        for precision in Precision::ALL {
            for planner in [true, false] {
                let options = CodeOptions {
                    precision,
                    planner,
                    benchmark: true,
                };
                let code = controller_code(&checked, strategy, options).expect("the law builds");
                let files = write_code(&code, dir.path()).expect("written");
                let exe = dir.path().join("bench");
                let out = strict_cc()
                    .arg("-o")
                    .arg(&exe)
                    .args(&files[1..])
                    .output()
                    .expect("cc runs");
                let what = format!("{strategy:?}, {precision:?}, planner {planner}");
                assert!(
                    out.status.success(),
                    "{what}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let run = Command::new(&exe).arg("2").output().expect("it runs");
                assert!(run.status.success(), "{what}: the benchmark runs");
                let text = String::from_utf8_lossy(&run.stdout);
                let lines: Vec<&str> = text.lines().collect();
                assert_eq!(lines.len(), 1 + usize::from(planner), "{what}: {text}");
                let name = &code.module.name;
                assert!(lines[0].starts_with(&format!("{name}_step: ")), "{text}");
                for line in lines {
                    let ns: f64 = line
                        .split_whitespace()
                        .nth(1)
                        .and_then(|v| v.parse().ok())
                        .unwrap_or(f64::NAN);
                    assert!(ns.is_finite() && ns >= 0.0, "{what}: {line}");
                    let calls = 2 * checked.samples(&checked.trajectory());
                    assert!(
                        line.ends_with(&format!("({calls} calls)")),
                        "{what}: {line}"
                    );
                }
            }
        }
    }
    let refused = Command::new(dir.path().join("bench"))
        .arg("0")
        .output()
        .expect("it runs");
    assert_eq!(refused.status.code(), Some(2), "no repeats is refused");
}

#[test]
fn the_interrupt_example_in_the_docs_compiles_against_the_generated_module() {
    let chapter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/controller-code.md"
    ))
    .expect("docs/controller-code.md");
    let section = chapter
        .split("## Calling it from the drive")
        .nth(1)
        .expect("docs/controller-code.md's section on calling the module");
    let example = section
        .split("```c\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("its C example");
    let checked = presets::default_scenario().check().expect("checks");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let module = controller_module(&checked, Strategy::CascadedPfc, CodeOptions::default())
        .expect("the law builds");
    let files = write_module(&module, dir.path()).expect("written");
    // The drive's functions, declared before the example and defined after it.
    let program = format!(
        "double encoder_position_m(void);\nvoid set_current_reference_a(double current_a);\n\
         {example}\nstatic double applied_a;\ndouble encoder_position_m(void) {{ return 0.0; }}\n\
         void set_current_reference_a(double current_a) {{ applied_a = current_a; }}\n\
         int main(void) {{\n    int k;\n    start_move();\n    for (k = 0; k < 10; ++k) {{\n        \
         control_isr_2khz();\n    }}\n    return applied_a > 0.0 ? 0 : 1;\n}}\n"
    );
    let main = dir.path().join("example.c");
    std::fs::write(&main, program).expect("written");
    let exe = dir.path().join("example");
    let out = strict_cc()
        .arg("-o")
        .arg(&exe)
        .arg(&main)
        .arg(&files[1])
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "docs/controller-code.md's example compiles: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().expect("it runs");
    assert!(
        run.status.success(),
        "the axis held at rest at the start is pushed forward by the move"
    );
}
