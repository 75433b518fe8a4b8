//! Plant sources shared by `examples/expand.rs`, `benches/expand.rs` and
//! the generated-code snapshots (`blf-codegen/tests/snapshots.rs`).

#![allow(dead_code)]

/// The paper's example 1, as the source a user writes.
pub fn ex1() -> String {
    "mod ex1 {
        pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
        pub fn g1(_x1: f64) -> f64 { 1.0 }
        pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
        pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
    }"
    .into()
}

/// The paper's example 2.
pub fn ex2() -> String {
    "mod ex2 {
        pub fn f1(x1: f64) -> f64 { x1 * x1 * (1.0 - x1) }
        pub fn g1(_x1: f64) -> f64 { 1.0 }
        pub fn f2(_x1: f64, _x2: f64) -> f64 { 0.0 }
        pub fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
        pub fn f3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 0.0 }
        pub fn g3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 1.0 }
    }"
    .into()
}

/// The benchmark family of order n.
pub fn family(n: usize) -> String {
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
    s + "}"
}
