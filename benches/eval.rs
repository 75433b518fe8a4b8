//! Evaluation time of the generated `control` (ns per call over 4096
//! admissible inputs) for the paper's examples and the benchmark family at
//! n = 4, 6, 8; and the laws with `barrier(...)` and `time_varying_bounds`
//! of the paper's examples against the plain ones.
//!
//! `cargo bench --bench eval [-- constraints]`

// The family functions take every state by position, used or not.
#![allow(clippy::too_many_arguments, unused_variables)]

use blf_runtime::prelude::*;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

blf_test_support::ex1!(pub mod ex1: f64);

blf_test_support::ex2!(pub mod ex2: f64);

blf_test_support::ex1!(pub mod ex1_z2: f64, barrier(z2));
blf_test_support::ex1!(pub mod ex1_moving: f64, time_varying_bounds);
blf_test_support::ex2!(pub mod ex2_z2_z3: f64, barrier(z2, z3));
blf_test_support::ex2!(pub mod ex2_moving: f64, time_varying_bounds, barrier(z3));

blf_test_support::family!(pub mod family4: f64, order = 4);
blf_test_support::family!(pub mod family6: f64, order = 6);
blf_test_support::family!(pub mod family8: f64, order = 8);

use blf_test_support::Rng;

/// 4096 admissible inputs: z1 inside 0.9·(−ka, kb), other states in (−1, 1).
pub fn inputs<const N: usize>(b: &Bounds) -> Vec<([f64; N], Reference<N>)> {
    let mut rng = Rng(42);
    (0..4096)
        .map(|_| {
            let yd = rng.uniform(-0.1, 0.1);
            let z1 = rng.uniform(-0.9 * b.ka(), 0.9 * b.kb());
            let x = std::array::from_fn(|i| {
                if i == 0 {
                    yd + z1
                } else {
                    rng.uniform(-1.0, 1.0)
                }
            });
            (
                x,
                Reference::new(yd, std::array::from_fn(|_| rng.uniform(-1.0, 1.0))),
            )
        })
        .collect()
}

/// Relative difference of `b` from `a`, against max(|a|, 1).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(1.0)
}

/// Times each variant (one pass over `calls` inputs) as a criterion
/// benchmark in group `group`, then all of them interleaved ([`paired`]).
pub fn side_by_side(
    c: &mut Criterion,
    group: &str,
    calls: usize,
    variants: &mut [(&str, &mut dyn FnMut() -> f64)],
) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(calls as u64));
    for (name, run) in variants.iter_mut() {
        g.bench_function(*name, |bench| bench.iter(&mut **run));
    }
    g.finish();
    paired(group, calls, variants);
}

/// Side-by-side timing robust to a machine whose speed drifts: each round
/// times every variant once (one pass over `calls` inputs, repeated until
/// the pass takes ≥ 2 ms), so per-round ratios compare like with like.
/// Variants come in pairs (baseline, contender); prints the median ns/call
/// of each and, per pair, the median of the per-round ratios
/// contender/baseline. Returns the medians.
pub fn paired(
    name: &str,
    calls: usize,
    variants: &mut [(&str, &mut dyn FnMut() -> f64)],
) -> Vec<f64> {
    use std::time::Instant;
    const ROUNDS: usize = 31;
    let time = |run: &mut dyn FnMut() -> f64, reps: usize| {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(run());
        }
        t.elapsed().as_secs_f64()
    };
    let reps: Vec<usize> = variants
        .iter_mut()
        .map(|(_, run)| {
            let mut r = 1;
            while time(*run, r) < 2e-3 {
                r *= 2;
            }
            r
        })
        .collect();
    let mut ns = vec![Vec::with_capacity(ROUNDS); variants.len()];
    for _ in 0..ROUNDS {
        for (k, (_, run)) in variants.iter_mut().enumerate() {
            ns[k].push(time(*run, reps[k]) * 1e9 / (reps[k] * calls) as f64);
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut line = format!("{name}:");
    for pair in (0..variants.len()).collect::<Vec<_>>().chunks(2) {
        for &k in pair {
            line += &format!(" {} {:.1} ns,", variants[k].0, median(ns[k].clone()));
        }
        if let [a, b] = *pair {
            let ratio = median((0..ROUNDS).map(|i| ns[b][i] / ns[a][i]).collect());
            line += &format!(" {}/{} {ratio:.2};", variants[b].0, variants[a].0);
        }
    }
    println!("{line} medians of {ROUNDS} interleaved rounds");
    ns.into_iter().map(median).collect()
}

fn bench_law<const N: usize>(c: &mut Criterion, name: &str, law: &impl Controller<N>, b: &Bounds) {
    let data = inputs::<N>(b);
    let mut group = c.benchmark_group("eval");
    group.throughput(Throughput::Elements(data.len() as u64));
    group.bench_function(name, |bench| {
        bench.iter(|| {
            let mut acc = 0.0;
            for (x, r) in &data {
                if let Ok(out) = law.control(black_box(x), black_box(r)) {
                    acc += out.u;
                }
            }
            acc
        })
    });
    group.finish();
}

fn eval(c: &mut Criterion) {
    let b1 = Bounds::new(0.46, 0.06).unwrap();
    let b2 = Bounds::new(0.21, 0.61).unwrap();
    bench_law(
        c,
        "ex1",
        &ex1::Unified::new(Gains::uniform(1.0).unwrap(), b1),
        &b1,
    );
    bench_law(
        c,
        "ex2",
        &ex2::Unified::new(Gains::uniform(1.0).unwrap(), b2),
        &b2,
    );
    bench_law(
        c,
        "family4",
        &family4::Unified::new(Gains::uniform(1.0).unwrap(), b1),
        &b1,
    );
    bench_law(
        c,
        "family6",
        &family6::Unified::new(Gains::uniform(1.0).unwrap(), b1),
        &b1,
    );
    bench_law(
        c,
        "family8",
        &family8::Unified::new(Gains::uniform(1.0).unwrap(), b1),
        &b1,
    );
}

/// `control` over `data` (the sum of u), and how many calls succeeded.
fn pass<const N: usize>(
    law: &impl Controller<N>,
    data: &[([f64; N], Reference<N>)],
) -> (f64, usize) {
    let (mut acc, mut ok) = (0.0, 0);
    for (x, r) in data {
        if let Ok(out) = law.control(black_box(x), black_box(r)) {
            acc += out.u;
            ok += 1;
        }
    }
    (acc, ok)
}

/// The entries of `d` whose `keep` is true.
fn only<T>(d: Vec<T>, keep: &[bool]) -> Vec<T> {
    d.into_iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(d, _)| d)
        .collect()
}

/// The inputs with z1's bounds moving: `b` with derivatives in (−0.1, 0.1).
fn moving<const N: usize, const M: usize>(
    data: &[([f64; N], Reference<N>)],
    b: &Bounds,
) -> Vec<([f64; N], Reference<N>)> {
    let mut rng = Rng(7);
    data.iter()
        .map(|(x, r)| {
            let mut d = || rng.uniform(-0.1, 0.1);
            let ka: [f64; M] = std::array::from_fn(|m| if m == 0 { b.ka() } else { d() });
            let kb: [f64; M] = std::array::from_fn(|m| if m == 0 { b.kb() } else { d() });
            (*x, r.with_bounds(ka, kb))
        })
        .collect()
}

/// The laws of `barrier(...)` and `time_varying_bounds` against the plain
/// law of the same plant, interleaved (`paired`): examples 1 and 2, the
/// later barriers wide enough that every input is inside them.
fn constraints(c: &mut Criterion) {
    let gains2 = Gains::uniform(1.0).unwrap();
    let gains3 = Gains::uniform(1.0).unwrap();
    let (b1, b2) = (
        Bounds::new(0.46, 0.06).unwrap(),
        Bounds::new(0.21, 0.61).unwrap(),
    );
    // The later barriers: (−10, 10); the inputs, those inside every
    // barrier of every law (all variants time the same calls).
    let wide = Bounds::new(10.0, 10.0).unwrap();
    let plain1 = ex1::Unified::new(gains2, b1);
    let z2 = ex1_z2::Unified::new(gains2, [b1, wide]);
    let moving1 = ex1_moving::Unified::new(gains2);
    let plain2 = ex2::Unified::new(gains3, b2);
    let z2_z3 = ex2_z2_z3::Unified::new(gains3, [b2, wide, wide]);
    let moving2 = ex2_moving::Unified::new(gains3, wide);
    let (d1, d2) = (inputs::<2>(&b1), inputs::<3>(&b2));
    let (d1m, d2m) = (moving::<2, 3>(&d1, &b1), moving::<3, 4>(&d2, &b2));
    let keep1: Vec<bool> = (0..d1.len())
        .map(|k| {
            z2.control(&d1[k].0, &d1[k].1).is_ok() && moving1.control(&d1m[k].0, &d1m[k].1).is_ok()
        })
        .collect();
    let keep2: Vec<bool> = (0..d2.len())
        .map(|k| {
            z2_z3.control(&d2[k].0, &d2[k].1).is_ok()
                && moving2.control(&d2m[k].0, &d2m[k].1).is_ok()
        })
        .collect();
    let (d1, d1m) = (only(d1, &keep1), only(d1m, &keep1));
    let (d2, d2m) = (only(d2, &keep2), only(d2m, &keep2));
    println!(
        "constraints: {} inputs of example 1, {} of example 2 inside every barrier",
        d1.len(),
        d2.len()
    );
    let (mut p1, mut p1b) = (|| pass(&plain1, &d1).0, || pass(&plain1, &d1).0);
    let (mut p2, mut p2b) = (|| pass(&plain2, &d2).0, || pass(&plain2, &d2).0);
    let mut c1 = || pass(&z2, &d1).0;
    let mut m1 = || pass(&moving1, &d1m).0;
    let mut c2 = || pass(&z2_z3, &d2).0;
    let mut m2 = || pass(&moving2, &d2m).0;
    let mut v1: Vec<(&str, &mut dyn FnMut() -> f64)> = vec![
        ("ex1", &mut p1),
        ("ex1_barrier_z2", &mut c1),
        ("ex1_plain_2", &mut p1b),
        ("ex1_moving", &mut m1),
    ];
    side_by_side(c, "constraints_ex1", d1.len(), &mut v1);
    let mut v2: Vec<(&str, &mut dyn FnMut() -> f64)> = vec![
        ("ex2", &mut p2),
        ("ex2_barrier_z2_z3", &mut c2),
        ("ex2_plain_2", &mut p2b),
        ("ex2_moving_barrier_z3", &mut m2),
    ];
    side_by_side(c, "constraints_ex2", d2.len(), &mut v2);
}

criterion_group!(benches, eval, constraints);
criterion_main!(benches);
