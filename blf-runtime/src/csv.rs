//! CSV output of a [`Trajectory`].
//!
//! One header line, then one row per sample:
//!
//! ```text
//! t,x1,..,xN,z1,..,zN,alpha1,..,alphaN,u,v,v_dot,yd
//! ```
//!
//! Every number is written with the shortest decimal form that parses back
//! to the same `f64` bits (`str::parse::<f64>` recovers it exactly); very
//! large or very small magnitudes use exponent notation (`1.5e-9`), and the
//! special values are written `NaN`, `inf` and `-inf`.
//!
//! ```
//! use blf_runtime::{Output, Reference, Trajectory, csv::write_csv};
//!
//! let mut traj = Trajectory::<2>::new();
//! let out = Output { u: -1.5, z: [0.1, 0.2], alpha: [0.3, -1.5], v: 0.01, v_dot: -0.02 };
//! traj.push(0.0, [0.3, 0.5], Reference::new(0.2, [0.0, 0.0]), out);
//!
//! let mut buf = Vec::new();
//! write_csv(&traj, &mut buf)?;
//! assert_eq!(
//!     String::from_utf8(buf).unwrap(),
//!     "t,x1,x2,z1,z2,alpha1,alpha2,u,v,v_dot,yd\n0,0.3,0.5,0.1,0.2,0.3,-1.5,-1.5,0.01,-0.02,0.2\n"
//! );
//! # Ok::<(), std::io::Error>(())
//! ```

use std::fmt::Write as _;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::Trajectory;

/// The header line (without its newline) for a state of dimension `n`.
fn header(n: usize) -> String {
    let mut h = String::from("t");
    for prefix in ["x", "z", "alpha"] {
        for i in 1..=n {
            // Writing into a String cannot fail.
            let _ = write!(h, ",{prefix}{i}");
        }
    }
    h.push_str(",u,v,v_dot,yd");
    h
}

/// Appends `v` with round-trip precision: Rust's shortest representation,
/// in exponent form when the positional one would be long.
fn push_f64(line: &mut String, v: f64) {
    let a = v.abs();
    // Both forms are exact (shortest round-trip digits); the exponent form
    // only keeps lines short for extreme magnitudes.
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        let _ = write!(line, "{v:e}");
    } else {
        let _ = write!(line, "{v}");
    }
}

/// Writes `traj` as CSV to `w` (buffered internally, flushed at the end).
///
/// The header is `t,x1,..,xN,z1,..,zN,alpha1,..,alphaN,u,v,v_dot,yd`; see
/// the [module documentation](self) for the number format.
///
/// # Errors
///
/// Any error of `w`.
pub fn write_csv<const N: usize, W: Write>(traj: &Trajectory<N>, w: W) -> io::Result<()> {
    let len = traj.len();
    let mut w = BufWriter::new(w);
    let mut line = header(N);
    line.push('\n');
    w.write_all(line.as_bytes())?;
    for k in 0..len {
        line.clear();
        let out = &traj.out()[k];
        push_f64(&mut line, traj.t()[k]);
        for &v in traj.x()[k].iter().chain(&out.z).chain(&out.alpha) {
            line.push(',');
            push_f64(&mut line, v);
        }
        for v in [out.u, out.v, out.v_dot, traj.reference()[k].yd()] {
            line.push(',');
            push_f64(&mut line, v);
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}

/// Writes `traj` as CSV to the file `path`, creating its parent directories
/// and replacing an existing file.
///
/// # Errors
///
/// As [`write_csv`], plus failures to create the directories or the file.
pub fn save_csv<const N: usize>(traj: &Trajectory<N>, path: impl AsRef<Path>) -> io::Result<()> {
    let path = path.as_ref();
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)?;
    }
    write_csv(traj, std::fs::File::create(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Output, Reference};

    fn sample<const N: usize>(k: usize) -> (f64, [f64; N], Reference<N>, Output<N>) {
        let s = k as f64;
        // Values with long decimal expansions and extreme magnitudes.
        let x = std::array::from_fn(|i| (s + 1.0) / 3.0 + i as f64 * std::f64::consts::PI);
        let z = std::array::from_fn(|i| -(s + 0.1) * 1e-7 / (i as f64 + 7.0));
        let alpha = std::array::from_fn(|i| 1e300 / (s + 3.0) - i as f64);
        let out = Output {
            u: -f64::MIN_POSITIVE * (s + 1.0),
            z,
            alpha,
            v: 0.1 + 0.2 * s,
            v_dot: -1.0 / (s + 7.0),
        };
        let r = Reference::new((s * 0.37).sin(), [0.0; N]);
        (s * 0.001, x, r, out)
    }

    fn traj<const N: usize>(len: usize) -> Trajectory<N> {
        let mut t = Trajectory::new();
        for k in 0..len {
            let (tk, x, r, o) = sample::<N>(k);
            t.push(tk, x, r, o);
        }
        t
    }

    fn to_string<const N: usize>(t: &Trajectory<N>) -> String {
        let mut buf = Vec::new();
        write_csv(t, &mut buf).unwrap();
        String::from_utf8(buf).unwrap()
    }

    #[test]
    fn header_n2_and_n3() {
        assert_eq!(
            to_string(&Trajectory::<2>::new()),
            "t,x1,x2,z1,z2,alpha1,alpha2,u,v,v_dot,yd\n"
        );
        assert_eq!(
            to_string(&Trajectory::<3>::new()),
            "t,x1,x2,x3,z1,z2,z3,alpha1,alpha2,alpha3,u,v,v_dot,yd\n"
        );
    }

    #[test]
    fn empty_trajectory_writes_only_the_header() {
        let s = to_string(&Trajectory::<1>::new());
        assert_eq!(s, "t,x1,z1,alpha1,u,v,v_dot,yd\n");
        assert_eq!(s.lines().count(), 1);
    }

    fn round_trip<const N: usize>() {
        let t = traj::<N>(50);
        let s = to_string(&t);
        let mut lines = s.lines();
        let cols = lines.next().unwrap().split(',').count();
        assert_eq!(cols, 1 + 3 * N + 4);
        let mut rows = 0;
        for (k, line) in lines.enumerate() {
            let vals: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
            assert_eq!(vals.len(), cols);
            let o = &t.out()[k];
            let mut expected = vec![t.t()[k]];
            expected.extend(t.x()[k]);
            expected.extend(o.z);
            expected.extend(o.alpha);
            expected.extend([o.u, o.v, o.v_dot, t.reference()[k].yd()]);
            for (got, want) in vals.iter().zip(&expected) {
                assert_eq!(got.to_bits(), want.to_bits(), "{got} vs {want} in {line}");
            }
            rows += 1;
        }
        assert_eq!(rows, 50);
    }

    #[test]
    fn values_round_trip_bit_exactly() {
        round_trip::<1>();
        round_trip::<2>();
        round_trip::<3>();
    }

    #[test]
    fn special_values_round_trip() {
        let mut line = String::new();
        for v in [
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            1e16,
            9.999999999999998e15,
            1e-5,
            9.99e-6,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            line.clear();
            push_f64(&mut line, v);
            assert_eq!(
                line.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{line}"
            );
            assert!(line.len() <= 24, "{line}");
        }
        line.clear();
        push_f64(&mut line, f64::NAN);
        assert!(line.parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn save_creates_parent_dirs() {
        let dir = std::env::temp_dir().join(format!("blf-csv-test-{}", std::process::id()));
        let path = dir.join("a/b/run.csv");
        let t = traj::<2>(4);
        save_csv(&t, &path).unwrap();
        let s = std::fs::read_to_string(&path).unwrap();
        assert_eq!(s, to_string(&t));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
