//! Runs the compiler on the paper's examples and the benchmark family
//! (f1 = 0.1·x1², f_i = 0.1·x_i·x1 + sin(x_(i−1)), g_i = 1 + x1²/(i+1)) and
//! reports, per plant, the COST of the generated `control`, the size of the
//! expression graph and the expansion time (median of repeated runs).
//!
//! `cargo run --release --example expand` for the table;
//! `cargo run --release --example expand -- --print ex2` prints the
//! generated module for `ex1`, `ex2` or `familyN` (through rustfmt if found);
//! `-- --barriers` the family with a barrier on every error, with and
//! without moving bounds.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use proc_macro2::TokenStream;

use blf_test_support::{ex1, ex2, family_source};

fn tokens(src: &str) -> TokenStream {
    src.parse().expect("valid tokens")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let plants: Vec<(String, &str)> = [
        ("ex1".to_string(), ex1!(source)),
        ("ex2".to_string(), ex2!(source)),
    ]
    .into_iter()
    .chain([2, 3, 4, 6, 8, 10, 12, 14, 16].into_iter().map(|n| {
        let src = family_source(n).expect("n ≤ 16");
        (format!("family{n}"), src)
    }))
    .collect();
    if let Some(pos) = args.iter().position(|a| a == "--print") {
        let name = args.get(pos + 1).map(String::as_str).unwrap_or("ex2");
        let Some((_, src)) = plants.iter().find(|(n, _)| n == name) else {
            eprintln!("unknown plant {name}; one of: ex1, ex2, family2..family16");
            std::process::exit(2);
        };
        let code = match blf_codegen::try_expand(TokenStream::new(), tokens(src)) {
            Ok(t) => t.to_string(),
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        println!("{}", rustfmt(&code).unwrap_or(code));
        return;
    }
    if args.iter().any(|a| a == "--barriers") {
        barriers();
        return;
    }
    println!(
        "| plant | n | COST add | mul | div | call | total | graph nodes | expansion (median) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, src) in &plants {
        let input = tokens(src);
        let mut times = Vec::new();
        let mut last = None;
        let runs = if ["family10", "family12", "family14", "family16"].contains(&name.as_str()) {
            5
        } else {
            11
        };
        for _ in 0..runs {
            let start = Instant::now();
            let compiled =
                blf_codegen::compile(TokenStream::new(), input.clone()).expect("compiles");
            times.push(start.elapsed().as_secs_f64());
            last = Some(compiled);
        }
        times.sort_by(f64::total_cmp);
        let c = last.expect("ran");
        println!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {:.2} ms |",
            c.order(),
            c.cost().add,
            c.cost().mul,
            c.cost().div,
            c.cost().call,
            c.cost().total(),
            c.nodes(),
            times[times.len() / 2] * 1e3
        );
    }
}

/// The median of `runs` compilations of `input` with `attr` (ms), and the
/// last result.
fn timed(attr: &str, input: &TokenStream, runs: usize) -> (f64, blf_codegen::Compiled) {
    let attr = tokens(attr);
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let start = Instant::now();
        let compiled = blf_codegen::compile(attr.clone(), input.clone()).expect("compiles");
        times.push(start.elapsed().as_secs_f64());
        last = Some(compiled);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2] * 1e3, last.expect("ran"))
}

/// `--barriers`: the family with a barrier on every error (`barrier(z2,
/// …, zn)`), with and without moving bounds on z1, next to the plain law.
fn barriers() {
    println!(
        "| n | COST, z1 only | COST, barrier(z2..zn) | expansion (median) | COST, + time_varying_bounds | expansion (median) |"
    );
    println!("|---|---|---|---|---|---|");
    for n in 2..=8 {
        let input = tokens(blf_test_support::family_source(n).expect("n ≤ 16"));
        let every: Vec<String> = (2..=n).map(|i| format!("z{i}")).collect();
        let every = format!("barrier({})", every.join(", "));
        let (_, plain) = timed("", &input, 1);
        let (t_barrier, barrier) = timed(&every, &input, 11);
        let (t_moving, moving) = timed(&format!("{every}, time_varying_bounds"), &input, 11);
        println!(
            "| {n} | {} | {} | {t_barrier:.2} ms | {} | {t_moving:.2} ms |",
            plain.cost().total(),
            barrier.cost().total(),
            moving.cost().total()
        );
    }
}

fn rustfmt(code: &str) -> Option<String> {
    let mut child = Command::new("rustfmt")
        .args(["--edition", "2024"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .ok()?;
    child.stdin.take()?.write_all(code.as_bytes()).ok()?;
    let out = child.wait_with_output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}
