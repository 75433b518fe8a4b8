//! Expansion time of the compiler (`blf_codegen::compile`, proc_macro2
//! tokens in and out) for the paper's examples and the benchmark family
//! f1 = 0.1·x1², f_i = 0.1·x_i·x1 + sin(x_(i−1)), g_i = 1 + x1²/(i+1).
//!
//! And the family with a barrier on every error (`barrier(z2, …, zn)`,
//! with and without `time_varying_bounds`), and the adaptive family
//! (`blf_test_support::adaptive_family!`: two unknowns, `adapt(a, b)`).
//!
//! `cargo bench --bench expand`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use proc_macro2::TokenStream;

fn tokens(src: &str) -> TokenStream {
    src.parse().expect("tokens")
}

fn expand(c: &mut Criterion) {
    let mut group = c.benchmark_group("expand");
    group.sample_size(10);
    group.bench_function("ex2", |b| {
        b.iter(|| {
            blf_codegen::compile(TokenStream::new(), tokens(blf_test_support::ex2!(source)))
                .expect("compiles")
        })
    });
    for n in [2, 4, 6, 8, 10, 12, 14, 16] {
        let input = tokens(blf_test_support::family_source(n).expect("n ≤ 16"));
        group.bench_with_input(BenchmarkId::new("family", n), &input, |b, input| {
            b.iter(|| blf_codegen::compile(TokenStream::new(), input.clone()).expect("compiles"))
        });
    }
    // A barrier on every error, with and without moving bounds on z1.
    for n in [2, 4, 6, 8] {
        let input = tokens(blf_test_support::family_source(n).expect("n ≤ 16"));
        let every: Vec<String> = (2..=n).map(|i| format!("z{i}")).collect();
        let every = format!("barrier({})", every.join(", "));
        for (name, attr) in [
            ("family_barriers", every.clone()),
            (
                "family_barriers_moving",
                format!("{every}, time_varying_bounds"),
            ),
        ] {
            let attr: TokenStream = attr.parse().expect("tokens");
            group.bench_with_input(BenchmarkId::new(name, n), &input, |b, input| {
                b.iter(|| blf_codegen::compile(attr.clone(), input.clone()).expect("compiles"))
            });
        }
    }
    let adapt: TokenStream = "adapt(a, b)".parse().expect("tokens");
    let sources = [
        (
            2,
            blf_test_support::adaptive_family!(source adaptive2, order = 2),
        ),
        (
            4,
            blf_test_support::adaptive_family!(source adaptive4, order = 4),
        ),
        (
            6,
            blf_test_support::adaptive_family!(source adaptive6, order = 6),
        ),
        (
            8,
            blf_test_support::adaptive_family!(source adaptive8, order = 8),
        ),
    ];
    for (n, source) in sources {
        let input = tokens(source);
        let cost = blf_codegen::compile(adapt.clone(), input.clone())
            .expect("compiles")
            .cost();
        println!(
            "adaptive family n = {n}: COST {} ({} add, {} mul, {} div, {} calls)",
            cost.total(),
            cost.add,
            cost.mul,
            cost.div,
            cost.call
        );
        group.bench_with_input(
            BenchmarkId::new("adaptive_family", n),
            &input,
            |b, input| {
                b.iter(|| blf_codegen::compile(adapt.clone(), input.clone()).expect("compiles"))
            },
        );
    }
    // The unknowns in f1 instead: every α_i reads θ̂, and the law grows
    // with every derivation it nests (timed up to n = 6; n = 8, one
    // expansion of about 25 s, only with BLF_BENCH_SLOW=1).
    let slow = std::env::var_os("BLF_BENCH_SLOW").is_some();
    let unmatched = [
        (
            2,
            blf_test_support::adaptive_family!(source unmatched2, order = 2, unknowns in f1),
        ),
        (
            4,
            blf_test_support::adaptive_family!(source unmatched4, order = 4, unknowns in f1),
        ),
        (
            6,
            blf_test_support::adaptive_family!(source unmatched6, order = 6, unknowns in f1),
        ),
        (
            8,
            blf_test_support::adaptive_family!(source unmatched8, order = 8, unknowns in f1),
        ),
    ];
    for (n, source) in unmatched {
        if n == 8 && !slow {
            continue;
        }
        let input = tokens(source);
        let start = std::time::Instant::now();
        let cost = blf_codegen::compile(adapt.clone(), input.clone())
            .expect("compiles")
            .cost();
        println!(
            "adaptive family, unknowns in f1, n = {n}: COST {} ({} add, {} mul, {} div, {} calls), one expansion {:.3} s",
            cost.total(),
            cost.add,
            cost.mul,
            cost.div,
            cost.call,
            start.elapsed().as_secs_f64()
        );
        if n <= 6 {
            group.bench_with_input(
                BenchmarkId::new("adaptive_family_f1", n),
                &input,
                |b, input| {
                    b.iter(|| blf_codegen::compile(adapt.clone(), input.clone()).expect("compiles"))
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, expand);
criterion_main!(benches);
