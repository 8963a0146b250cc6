//! Engine benchmarks: one 2-s run through the public path (check, design, run, metrics), the
//! same run of each strategy, the GUI's re-simulation of four strategies, the paper's
//! comparison (16 runs), a 200-case robustness envelope, the loop analysis of the stability view,
//! and one auto-tune.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, criterion_group, criterion_main};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::{simulate, simulate_all};
use pfc_workbench::engine::studies::autotune::{AutoTuneConfig, autotune};
use pfc_workbench::engine::studies::compare::Comparison;
use pfc_workbench::engine::studies::envelope::{self, MismatchRanges, Sampling};

/// The binary's allocator (`src/main.rs`), so that a run costs here what it costs there.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn engine(c: &mut Criterion) {
    let raw = presets::default_scenario();
    // What the GUI, a sweep or an auto-tune pays per run: check the edited scenario, design the
    // controller, discretise the plant, plan and sample the move, run it and score it.
    c.bench_function("public_run__check_and_simulate_default_scenario", |b| {
        b.iter(|| black_box(&raw).check().and_then(|c| simulate(&c)))
    });
    let scenario = raw.check().expect("default checks");
    c.bench_function("simulate__default_scenario", |b| {
        b.iter(|| simulate(black_box(&scenario)))
    });
    for strategy in Strategy::ALL {
        let s = scenario.with_strategy(strategy);
        c.bench_function(&format!("simulate__{}_jerk", strategy.key()), |b| {
            b.iter(|| simulate(black_box(&s)))
        });
    }
    c.bench_function("gui_resimulate__four_strategies", |b| {
        b.iter(|| simulate_all(black_box(&scenario), &Strategy::ALL))
    });
    c.bench_function("compare__paper_16_runs", |b| {
        b.iter(|| Comparison::run(black_box(&scenario)))
    });
    let ranges = MismatchRanges::default();
    let sampling = Sampling::Random {
        cases: 200,
        seed: 1,
    };
    c.bench_function("envelope__cascaded_pfc_200_cases", |b| {
        b.iter(|| {
            envelope::run(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &ranges,
                sampling,
            )
        })
    });
    c.bench_function("stability__four_strategies", |b| {
        b.iter(|| {
            Strategy::ALL.map(|strategy| linear::analyse(black_box(&scenario), strategy).is_ok())
        })
    });
}

fn tuning(c: &mut Criterion) {
    let scenario = presets::default_scenario().check().expect("default checks");
    let mut group = c.benchmark_group("autotune");
    group.sample_size(10);
    let config = AutoTuneConfig::default();
    let cancel = AtomicBool::new(false);
    group.bench_function("cascaded_pfc_nominal", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &config,
                &|_| {},
                &cancel,
            )
        })
    });
    let robust = AutoTuneConfig {
        tune_jerk_time: true,
        robust: Some((
            MismatchRanges::default(),
            Sampling::Random { cases: 16, seed: 1 },
        )),
        ..AutoTuneConfig::default()
    };
    group.bench_function("cascaded_pfc_jerk_robust_16_cases", |b| {
        b.iter(|| {
            autotune(
                black_box(&scenario),
                Strategy::CascadedPfc,
                &robust,
                &|_| {},
                &cancel,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, engine, tuning);
criterion_main!(benches);
