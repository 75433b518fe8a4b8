//! The generated code of the paper's examples 1 and 2, as `cargo expand`
//! would show it (formatted by rustfmt), kept in `tests/snapshots/`: a
//! change of the emitted law shows in review as a diff of these files.
//! Accept a deliberate change with `INSTA_UPDATE=always cargo test -p
//! blf-codegen --test snapshots` (or `cargo insta review`).

use std::io::Write;
use std::process::{Command, Stdio};

fn expanded(attr: proc_macro2::TokenStream, module: proc_macro2::TokenStream) -> String {
    let tokens = blf_codegen::try_expand(attr, module).unwrap_or_else(|e| panic!("{e}"));
    let mut rustfmt = Command::new("rustfmt")
        .args(["--edition", "2024", "--emit", "stdout"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("rustfmt (part of the pinned toolchain)");
    rustfmt
        .stdin
        .take()
        .expect("stdin")
        .write_all(tokens.to_string().as_bytes())
        .expect("write to rustfmt");
    let out = rustfmt.wait_with_output().expect("rustfmt output");
    assert!(out.status.success(), "rustfmt failed");
    String::from_utf8(out.stdout).expect("utf-8")
}

#[test]
fn example_1_unified_and_tee() {
    let module = quote::quote! {
        pub mod ex1 {
            pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
            pub fn g1(_x1: f64) -> f64 { 1.0 }
            pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
            pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
        }
    };
    insta::assert_snapshot!(expanded(
        quote::quote!(laws(unified, tee2009(p = 2))),
        module
    ));
}

#[test]
fn example_2_unified_and_tee() {
    let module = quote::quote! {
        pub mod ex2 {
            pub fn f1(x1: f64) -> f64 { x1 * x1 * (1.0 - x1) }
            pub fn g1(_x1: f64) -> f64 { 1.0 }
            pub fn f2(_x1: f64, _x2: f64) -> f64 { 0.0 }
            pub fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
            pub fn f3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 0.0 }
            pub fn g3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 1.0 }
        }
    };
    insta::assert_snapshot!(expanded(
        quote::quote!(laws(unified, tee2009(p = 4))),
        module
    ));
}
