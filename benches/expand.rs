//! Expansion time of the compiler (`blf_codegen::compile`, proc_macro2
//! tokens in and out) for the paper's examples and the benchmark family
//! f1 = 0.1·x1², f_i = 0.1·x_i·x1 + sin(x_(i−1)), g_i = 1 + x1²/(i+1).
//!
//! `cargo bench --bench expand`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use proc_macro2::TokenStream;

/// The benchmark family of order n, as the tokens a user would write.
fn family(n: usize) -> TokenStream {
    let mut s = format!("mod family{n} {{");
    for i in 1..=n {
        let params: Vec<String> = (1..=i).map(|k| format!("x{k}: f64")).collect();
        let params = params.join(", ");
        let f = if i == 1 {
            "0.1 * x1 * x1".to_string()
        } else {
            format!("0.1 * x{i} * x1 + x{}.sin()", i - 1)
        };
        s += &format!("pub fn f{i}({params}) -> f64 {{ {f} }}\n");
        s += &format!(
            "pub fn g{i}({params}) -> f64 {{ 1.0 + x1 * x1 / {}.0 }}\n",
            i + 1
        );
    }
    (s + "}").parse().expect("tokens")
}

fn ex2() -> TokenStream {
    "mod ex2 {
        pub fn f1(x1: f64) -> f64 { x1 * x1 * (1.0 - x1) }
        pub fn g1(_x1: f64) -> f64 { 1.0 }
        pub fn f2(_x1: f64, _x2: f64) -> f64 { 0.0 }
        pub fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
        pub fn f3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 0.0 }
        pub fn g3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 1.0 }
    }"
    .parse()
    .expect("tokens")
}

fn expand(c: &mut Criterion) {
    let mut group = c.benchmark_group("expand");
    group.sample_size(10);
    group.bench_function("ex2", |b| {
        b.iter(|| blf_codegen::compile(TokenStream::new(), ex2()).expect("compiles"))
    });
    for n in [2, 4, 6, 8, 10, 12] {
        let input = family(n);
        group.bench_with_input(BenchmarkId::new("family", n), &input, |b, input| {
            b.iter(|| blf_codegen::compile(TokenStream::new(), input.clone()).expect("compiles"))
        });
    }
    group.finish();
}

criterion_group!(benches, expand);
criterion_main!(benches);
