//! `python-vectors DIR`: writes `DIR/load_zoh.csv`, a sampled closed loop
//! of `load` that the FMU test reproduces, and `DIR/MODULE.jsonl` for each module of
//! `plants.rs`: a first line with the laws' constructor arguments, then one
//! line per law and point with the inputs and what the Rust law returns
//! (`u`, and `control`'s outputs, or the error's message). The Python tests
//! (`tests/python/test_export.py`) call the exported classes at the same
//! points and demand the same bits and the same messages.
//!
//! Floats are written in Rust's shortest round-trip form (NaN and ±∞ as
//! JSON's `NaN`, `Infinity`), which Python parses to the same f64; an f32
//! value is written as the f64 it converts to exactly.

use std::fmt::Write as _;
use std::path::Path;

use blf_runtime::{AdaptiveController, Bounds, ControlError, Controller, Gains, Reference};
use blf_test_support::Rng;

#[allow(dead_code)]
mod plants {
    include!("../plants.rs");
}

/// Points per law.
const POINTS: usize = 400;

fn num(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "Infinity" } else { "-Infinity" }.into()
    } else {
        format!("{v:?}")
    }
}

fn list(values: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = values.into_iter().map(num).collect();
    format!("[{}]", items.join(", "))
}

/// Values a hostile point puts in one of its inputs.
const HOSTILE: [f64; 8] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    5e-324,
    0.0,
    -0.0,
];

/// The inputs of one call: x, θ̂ (adaptive laws), y_d and its
/// derivatives, z1's moving bounds (`time_varying_bounds`).
struct Point {
    x: Vec<f64>,
    theta_hat: Vec<f64>,
    yd: Vec<f64>,
    ka_t: Vec<f64>,
    kb_t: Vec<f64>,
}

impl Point {
    /// A point with z1 mostly inside (−0.5, 0.6) and small other
    /// states; a quarter of them carry one hostile value.
    fn random(rng: &mut Rng, n: usize, q: usize, moving: bool) -> Point {
        let yd: Vec<f64> = (0..=n).map(|_| rng.uniform(-0.3, 0.3)).collect();
        let mut x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.4, 0.4)).collect();
        x[0] = yd[0] + rng.uniform(-0.6, 0.7);
        let theta_hat = (0..q).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let bound = |rng: &mut Rng| {
            let mut b: Vec<f64> = (0..=n).map(|_| rng.uniform(-0.5, 0.5)).collect();
            b[0] = rng.uniform(0.3, 0.8);
            b
        };
        let (ka_t, kb_t) = if moving {
            (bound(rng), bound(rng))
        } else {
            (Vec::new(), Vec::new())
        };
        let mut p = Point {
            x,
            theta_hat,
            yd,
            ka_t,
            kb_t,
        };
        if rng.next_u64().is_multiple_of(4) {
            let value = HOSTILE[(rng.next_u64() % HOSTILE.len() as u64) as usize];
            let mut slots: Vec<&mut f64> =
                p.x.iter_mut()
                    .chain(&mut p.theta_hat)
                    .chain(&mut p.yd)
                    .chain(&mut p.ka_t)
                    .chain(&mut p.kb_t)
                    .collect();
            let k = (rng.next_u64() % slots.len() as u64) as usize;
            *slots[k] = value;
        }
        p
    }

    /// The same point in f32 (each value rounded once), as f64.
    fn rounded_to_f32(self) -> Point {
        let r = |v: Vec<f64>| v.into_iter().map(|v| f64::from(v as f32)).collect();
        Point {
            x: r(self.x),
            theta_hat: r(self.theta_hat),
            yd: r(self.yd),
            ka_t: r(self.ka_t),
            kb_t: r(self.kb_t),
        }
    }

    fn json(&self) -> String {
        let mut s = format!(
            "\"x\": {}, \"yd\": {}",
            list(self.x.iter().copied()),
            list(self.yd.iter().copied())
        );
        if !self.theta_hat.is_empty() {
            let _ = write!(
                s,
                ", \"theta_hat\": {}",
                list(self.theta_hat.iter().copied())
            );
        }
        if !self.ka_t.is_empty() {
            let _ = write!(
                s,
                ", \"ka_t\": {}, \"kb_t\": {}",
                list(self.ka_t.iter().copied()),
                list(self.kb_t.iter().copied())
            );
        }
        s
    }
}

/// `control`'s outputs: u, z, alpha, v, v_dot, theta_hat_dot (empty for a
/// law that does not adapt).
type Outputs<const N: usize> = (f64, [f64; N], [f64; N], f64, f64, Vec<f64>);

/// One line: the law, the point, and u's and control's results.
fn line<const N: usize>(
    law: &str,
    point: &Point,
    u: Result<f64, ControlError>,
    control: Result<Outputs<N>, ControlError>,
) -> String {
    let u = match u {
        Ok(u) => format!("\"u\": {}", num(u)),
        Err(e) => format!("\"u_error\": {:?}", e.to_string()),
    };
    let control = match control {
        Ok((u, z, alpha, v, v_dot, theta_hat_dot)) => {
            let mut s = format!(
                "\"control\": {{\"u\": {}, \"z\": {}, \"alpha\": {}, \"v\": {}, \"v_dot\": {}",
                num(u),
                list(z),
                list(alpha),
                num(v),
                num(v_dot)
            );
            if !theta_hat_dot.is_empty() {
                let _ = write!(s, ", \"theta_hat_dot\": {}", list(theta_hat_dot));
            }
            s + "}"
        }
        Err(e) => format!("\"control_error\": {:?}", e.to_string()),
    };
    format!("{{\"law\": {law:?}, {}, {u}, {control}}}\n", point.json())
}

fn arr<const W: usize, S: Copy>(v: &[f64], cast: impl Fn(f64) -> S) -> [S; W] {
    std::array::from_fn(|i| cast(v[i]))
}

/// The lines of a law that is not adaptive, f64.
macro_rules! plain {
    ($out:ident, $rng:ident, $n:literal, moving = $moving:literal, [$($name:literal => $law:expr),+]) => {{
        $(plain!(@one $out, $rng, $name, $law, $n, $moving);)+
    }};
    (@one $out:ident, $rng:ident, $name:literal, $law:expr, $n:literal, $moving:literal) => {{
        let law = $law;
        for _ in 0..POINTS {
            let p = Point::random(&mut $rng, $n, 0, $moving);
            let mut r = Reference::<$n, f64>::new(p.yd[0], arr(&p.yd[1..], |v| v));
            if $moving {
                r = r.with_bounds::<{ $n + 1 }>(arr(&p.ka_t, |v| v), arr(&p.kb_t, |v| v));
            }
            let x: [f64; $n] = arr(&p.x, |v| v);
            let control = Controller::control(&law, &x, &r)
                .map(|o| (o.u, o.z, o.alpha, o.v, o.v_dot, Vec::new()));
            $out += &line($name, &p, law.u(&x, &r), control);
        }
    }};
}

fn ex1(rng: &mut Rng) -> String {
    use plants::ex1::*;
    let gains = || Gains::new([2.0, 1.0]).unwrap();
    let bounds = Bounds::new(0.5, 0.6).unwrap();
    let mut out = "{\"gains\": [2.0, 1.0], \"ka\": 0.5, \"kb\": 0.6}\n".to_string();
    let mut rng = Rng(rng.next_u64());
    plain!(out, rng, 2, moving = false, [
        "Unified" => Unified::new(gains(), bounds),
        "Tee2009" => Tee2009::new(gains(), bounds),
        "Sblf" => Sblf::new(gains(), bounds),
        "Quadratic" => Quadratic::new(gains(), bounds),
        "Tan" => Tan::new(gains(), bounds),
        "Universal" => Universal::new(gains(), bounds)
    ]);
    out
}

fn chain3(rng: &mut Rng) -> String {
    use plants::chain3::*;
    let gains = || Gains::new([2.0, 1.0, 1.5]).unwrap();
    let b = |ka, kb| Bounds::new(ka, kb).unwrap();
    let bounds = [b(0.5, 0.6), b(2.0, 2.5), b(4.0, 5.0)];
    let mut out =
        "{\"gains\": [2.0, 1.0, 1.5], \"ka\": [0.5, 2.0, 4.0], \"kb\": [0.6, 2.5, 5.0]}\n"
            .to_string();
    let mut rng = Rng(rng.next_u64());
    plain!(out, rng, 3, moving = false, [
        "Unified" => Unified::new(gains(), bounds),
        "Sblf" => Sblf::new(gains(), bounds)
    ]);
    out
}

fn funnel(rng: &mut Rng) -> String {
    use plants::funnel::*;
    let law = Unified::new(
        Gains::new([2.0, 1.0]).unwrap(),
        Bounds::new(2.0, 2.5).unwrap(),
    );
    let mut out = "{\"gains\": [2.0, 1.0], \"ka\": 2.0, \"kb\": 2.5}\n".to_string();
    let mut rng = Rng(rng.next_u64());
    plain!(out, rng, 2, moving = true, ["Unified" => law]);
    out
}

/// The lines of an adaptive law (one unknown, f64).
macro_rules! adaptive {
    ($out:ident, $rng:ident, $name:literal, $law:expr) => {{
        let law = $law;
        for _ in 0..POINTS {
            let p = Point::random(&mut $rng, 2, 1, false);
            let r = Reference::<2, f64>::new(p.yd[0], arr(&p.yd[1..], |v| v));
            let x: [f64; 2] = arr(&p.x, |v| v);
            let theta_hat: [f64; 1] = arr(&p.theta_hat, |v| v);
            let control = AdaptiveController::control(&law, &x, &theta_hat, &r)
                .map(|o| (o.u, o.z, o.alpha, o.v, o.v_dot, o.theta_hat_dot.to_vec()));
            $out += &line($name, &p, law.u(&x, &theta_hat, &r), control);
        }
    }};
}

fn load(rng: &mut Rng) -> String {
    use plants::load::*;
    let gains = || Gains::new([2.0, 1.0]).unwrap();
    let bounds = Bounds::new(0.5, 0.6).unwrap();
    let params = || Params { b: 1.5, d: 0.3 };
    let gamma = || blf_runtime::Adaptation::new([0.5]).unwrap();
    let mut out = "{\"gains\": [2.0, 1.0], \"ka\": 0.5, \"kb\": 0.6, \"params\": {\"b\": 1.5, \"d\": 0.3}, \"gamma\": [0.5]}\n".to_string();
    let mut rng = Rng(rng.next_u64());
    adaptive!(
        out,
        rng,
        "Unified",
        Unified::new(gains(), bounds, params(), gamma())
    );
    adaptive!(
        out,
        rng,
        "Sblf",
        Sblf::new(gains(), bounds, params(), gamma())
    );
    out
}

/// The lines of an f32 law.
macro_rules! single {
    ($out:ident, $rng:ident, $name:literal, $law:expr) => {{
        let law = $law;
        for _ in 0..POINTS {
            let p = Point::random(&mut $rng, 2, 0, false).rounded_to_f32();
            let r = Reference::<2, f32>::new(p.yd[0] as f32, arr(&p.yd[1..], |v| v as f32));
            let x: [f32; 2] = arr(&p.x, |v| v as f32);
            let wide = |a: [f32; 2]| a.map(f64::from);
            let control = Controller::control(&law, &x, &r).map(|o| {
                (
                    f64::from(o.u),
                    wide(o.z),
                    wide(o.alpha),
                    f64::from(o.v),
                    f64::from(o.v_dot),
                    Vec::new(),
                )
            });
            $out += &line($name, &p, law.u(&x, &r).map(f64::from), control);
        }
    }};
}

fn single(rng: &mut Rng) -> String {
    use plants::single::*;
    let gains = || Gains::new([2.0f32, 1.0]).unwrap();
    let bounds = Bounds::new(0.5f32, 0.6).unwrap();
    let mut out = "{\"gains\": [2.0, 1.0], \"ka\": 0.5, \"kb\": 0.6}\n".to_string();
    let mut rng = Rng(rng.next_u64());
    single!(out, rng, "Unified", Unified::new(gains(), bounds));
    single!(out, rng, "Tan", Tan::new(gains(), bounds));
    out
}

/// The sampled loop the FMU test reproduces: `load`'s unified law, held
/// for 1 ms, on the plant with d = 0.3 (the law's estimate starts at 0),
/// y_d = 0.2·sin t, 5 s: `t,x1,x2,theta_hat1` at each sample.
fn load_zoh() -> Result<String, String> {
    use blf_runtime::sim::{Rig, Settings, simulate_adaptive_on};
    use plants::load::*;
    let params = Params { b: 1.5, d: 0.3 };
    let law = Unified::new(
        Gains::new([2.0, 1.0]).unwrap(),
        Bounds::new(0.5, 0.6).unwrap(),
        params,
        blf_runtime::Adaptation::new([0.5]).unwrap(),
    );
    let yd = blf_runtime::signal::sine(0.2, 1.0, 0.0);
    let settings = Settings::new(5.0, 1e-3).map_err(|e| e.to_string())?;
    let rig = Rig::new().zoh(1e-3, 0.0).map_err(|e| e.to_string())?;
    let run = simulate_adaptive_on(
        &Plant::new(params),
        &law,
        &yd,
        [0.1, 0.0],
        [0.0],
        &settings,
        &rig,
    )
    .map_err(|e| e.error.to_string())?;
    let mut out = "t,x1,x2,theta_hat1\n".to_string();
    let traj = run.trajectory();
    for ((t, x), th) in traj.t().iter().zip(traj.x()).zip(run.theta_hat()) {
        let _ = writeln!(
            out,
            "{},{},{},{}",
            num(*t),
            num(x[0]),
            num(x[1]),
            num(th[0])
        );
    }
    Ok(out)
}

fn main() -> std::process::ExitCode {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: python-vectors DIR");
        return std::process::ExitCode::from(2);
    };
    let dir = Path::new(&dir);
    let mut rng = Rng(2026);
    type Lines = fn(&mut Rng) -> String;
    let modules: [(&str, Lines); 5] = [
        ("ex1", ex1),
        ("chain3", chain3),
        ("funnel", funnel),
        ("load", load),
        ("single", single),
    ];
    for (name, lines) in modules {
        let path = dir.join(format!("{name}.jsonl"));
        if let Err(e) =
            std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&path, lines(&mut rng)))
        {
            eprintln!("python-vectors: cannot write {}: {e}", path.display());
            return std::process::ExitCode::FAILURE;
        }
        println!("{}", path.display());
    }
    let path = dir.join("load_zoh.csv");
    match load_zoh() {
        Ok(table) => {
            if let Err(e) = std::fs::write(&path, table) {
                eprintln!("python-vectors: cannot write {}: {e}", path.display());
                return std::process::ExitCode::FAILURE;
            }
        }
        Err(e) => {
            eprintln!("python-vectors: the sampled loop failed: {e}");
            return std::process::ExitCode::FAILURE;
        }
    }
    println!("{}", path.display());
    std::process::ExitCode::SUCCESS
}
