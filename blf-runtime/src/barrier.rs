//! Barrier functions evaluated accurately.
//!
//! The unified ABLF V1(z) = ka·ln(ka/(ka+z)) + kb·ln(kb/(kb−z)) sums two
//! logarithms of size ≈ ±z that cancel near z = 0; written as
//! V1 = ka·φ(z/ka) + kb·φ(−z/kb) with φ(x) = x − ln(1+x) it keeps full
//! relative accuracy down to the smallest z.

/// φ(x) = x − ln(1 + x) for x > −1, within 2.1e-15 relative (+∞ at −1 and
/// at +∞, NaN below −1 or for NaN). The bound is measured, not proven: the
/// worst of 8298 points against mpmath, dense where it is largest (just
/// below x = −0.25, where x − f rounds), is 2.0e-15.
///
/// Inline, with no call into libm and one branch (on the range, which the
/// laws' arguments never leave). For 1 + x below 1e300,
/// 1 + x = 2ᵏ·m with m in [0.75, 1.5), f = m − 1 formed from x without
/// rounding when k = 0, and ln(1 + f) = f − f²/2 + s·(f²/2 + z·Q(z)) with
/// s = f/(2 + f), z = s² ≤ 0.04 and Q a degree-7 polynomial
/// (`scripts/phi_reference.py` fits it and measures the bound against
/// mpmath). For k = 0 the f terms cancel exactly, which is where φ is
/// small.
///
/// ```
/// use blf_runtime::barrier::phi;
/// // φ(x) ≈ x²/2 near 0: no cancellation even at 1e-10.
/// let x = 1e-10;
/// assert!((phi(x) / (x * x / 2.0) - 1.0).abs() < 1e-9);
/// assert!((phi(1.0) - (1.0 - 2f64.ln())).abs() < 1e-16);
/// ```
#[inline]
pub fn phi(x: f64) -> f64 {
    phi_lanes([x])[0]
}

/// φ of two arguments at once, bit for bit [`phi`] of each: the two
/// evaluations are written lane by lane so that the compiler can run them
/// as one vector (V₁ of the unified law needs φ(z₁/ka) and φ(−z₁/kb)).
///
/// ```
/// use blf_runtime::barrier::{phi, phi_pair};
/// let [a, b] = phi_pair([0.03 / 0.46, -0.03 / 0.06]);
/// assert_eq!((a.to_bits(), b.to_bits()), (phi(0.03 / 0.46).to_bits(), phi(-0.5).to_bits()));
/// let [c, d] = phi_pair([-1.0, 0.25]);
/// assert_eq!((c, d), (f64::INFINITY, phi(0.25)));
/// ```
#[inline]
pub fn phi_pair(x: [f64; 2]) -> [f64; 2] {
    phi_lanes(x)
}

/// φ of each lane: one branch on whether every lane is in the scaling's
/// range, then the same operations in every lane, so that L lanes vectorize.
#[inline(always)]
fn phi_lanes<const L: usize>(x: [f64; L]) -> [f64; L] {
    let y = x.map(|x| 1.0 + x);
    if y.iter().fold(true, |ok, &y| ok & (0.0 < y) & (y < 1e300)) {
        phi_reduced(x, y)
    } else {
        x.map(phi_edge)
    }
}

/// φ one lane at a time, for pairs with a lane outside the scaling's range.
#[cold]
fn phi_edge(x: f64) -> f64 {
    let y = 1.0 + x;
    if 0.0 < y && y < 1e300 {
        phi_reduced([x], [y])[0]
    } else if y >= 1e300 {
        // ln(1 + x) < 710 is below half an ulp of x here, so φ(x) rounds to
        // x (and φ(+∞) = +∞); no call to `ln` anywhere.
        x
    } else if y == 0.0 {
        f64::INFINITY
    } else {
        f64::NAN
    }
}

/// φ of lanes whose y = 1 + x lie in (0, 1e300).
#[inline(always)]
fn phi_reduced<const L: usize>(x: [f64; L], y: [f64; L]) -> [f64; L] {
    // ln 2 with its low 11 bits cleared (k·LN2_HI is exact) and the rest.
    const LN2_HI: f64 = 0.6931471805598903;
    const LN2_LO: f64 = 5.497923018708371e-14;
    // Q(z) ≈ Σ 2zʲ/(2j + 3) on [0, 0.0401], relative error 3.9e-17.
    const Q: [f64; 8] = [
        0.6666666666666666,
        0.4000000000000794,
        0.28571428567275936,
        0.2222222304835159,
        0.18181737626302938,
        0.15388867805613718,
        0.13209708242059462,
        0.13609030262858499,
    ];
    // 1.5·2⁵²: its bits plus a small integer k are the float 1.5·2⁵² + k.
    const MAGIC: f64 = 6755399441055744.0;
    // k rounds the exponent of y up when its mantissa is ≥ 1.5 (wrapping:
    // k < 0 is its two's complement); 2⁻ᵏ and k as a float from its bits.
    let k = y.map(|y| ((y.to_bits() + (1 << 51)) >> 52).wrapping_sub(1023));
    let scale = k.map(|k| f64::from_bits(1023u64.wrapping_sub(k) << 52));
    let kf = k.map(|k| f64::from_bits(MAGIC.to_bits().wrapping_add(k)) - MAGIC);
    let mut out = [0.0; L];
    for i in 0..L {
        let f = x[i] * scale[i] + (scale[i] - 1.0);
        let s = f / (2.0 + f);
        let z = s * s;
        let hfsq = 0.5 * f * f;
        // Estrin's scheme: a short dependency chain.
        let z2 = z * z;
        let q = (Q[0] + Q[1] * z)
            + z2 * (Q[2] + Q[3] * z)
            + (z2 * z2) * ((Q[4] + Q[5] * z) + z2 * (Q[6] + Q[7] * z));
        out[i] = ((x[i] - f) - kf[i] * LN2_HI) + ((hfsq - kf[i] * LN2_LO) - s * (hfsq + z * q));
    }
    out
}

/// R_k(w) = (ln(1 + w) − Σ_(j<k) (−1)^(j+1)·w^j/j)/w^k for w > −1: the
/// remainder of ln(1 + w)'s series after k − 1 terms, over w^k. Smooth at
/// w = 0, where it is (−1)^(k+1)/k, and closed under differentiation:
/// R_k′ = (−1)^k/(1 + w) − k·R_(k+1). The laws with moving bounds
/// (`time_varying_bounds`) evaluate ∂V₁/∂ka·ka′/r(z₁) through R₂ (φ(w) =
/// −w²·R₂(w)), and their derivatives through R₃, R₄, …, with no
/// cancellation at z₁ = 0.
///
/// Below |w| = 1/2 the series Σ_(m=0..M−1) (−1)^(m+k+1)·w^m/(m + k) by
/// Horner's rule, with as many terms M as |w| needs for |w|^M/M below
/// 0.5⁶¹/61 < 1e-20, what 61 terms leave at 1/2 (8 below |w| = 0.0039, 12,
/// 16, 24, 32, 44, and 61 up to 1/2: a call near
/// z₁ = 0 costs a seventh of one near |w| = 1/2); from there R₁ =
/// ln(1 + w)/w and R_(j+1) = (R_j − (−1)^(j+1)/j)/w, which loses about
/// k·2^(k−1) ulps at |w| = 1/2 (and less beyond). k = 0 is taken as 1.
///
/// ```
/// use blf_runtime::barrier::{ln_rem, phi};
/// assert_eq!(ln_rem(2, 0.0), -0.5);
/// let w = 1e-9;
/// assert!((-w * w * ln_rem(2, w) / phi(w) - 1.0).abs() < 1e-15);
/// // R₁(w) = w·R₂(w) + 1.
/// let w = 0.75;
/// assert!((ln_rem(1, w) - (w * ln_rem(2, w) + 1.0)).abs() < 1e-15);
/// ```
pub fn ln_rem(k: u32, w: f64) -> f64 {
    let k = k.max(1);
    if w.abs() < 0.5 {
        let mut acc = 0.0;
        for m in (0..ln_rem_terms(w.abs())).rev() {
            let sign = if (m + k) % 2 == 1 { 1.0 } else { -1.0 };
            acc = acc * w + sign / f64::from(m + k);
        }
        acc
    } else {
        let mut r = crate::__private::math::ln_1p(w) / w;
        for j in 1..k {
            let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
            r = (r - sign / f64::from(j)) / w;
        }
        r
    }
}

/// The number of terms of [`ln_rem`]'s series at |w| = `a` < 1/2: the
/// fewest M of the ladder with a^M/M ≤ 0.5⁶¹/61 (each bound below is
/// (M·0.5⁶¹/61)^(1/M) rounded down). The exported C has the same ladder.
fn ln_rem_terms(a: f64) -> u32 {
    if a < 0.0039 {
        8
    } else if a < 0.0256 {
        12
    } else if a < 0.065 {
        16
    } else if a < 0.165 {
        24
    } else if a < 0.261 {
        32
    } else if a < 0.379 {
        44
    } else {
        61
    }
}

/// The unified ABLF V1(z1) on (−ka, kb) (NaN outside).
///
/// ```
/// use blf_runtime::barrier::unified_v1;
/// let (ka, kb, z) = (0.46f64, 0.06f64, 0.03f64);
/// let naive = ka * (ka / (ka + z)).ln() + kb * (kb / (kb - z)).ln();
/// assert!((unified_v1(z, ka, kb) - naive).abs() < 1e-15);
/// assert_eq!(unified_v1(0.0, ka, kb), 0.0);
/// ```
pub fn unified_v1(z1: f64, ka: f64, kb: f64) -> f64 {
    ka * phi(z1 / ka) + kb * phi(-z1 / kb)
}

/// r(z1) = V1′(z1) = (ka + kb)·z1 / ((ka + z1)(kb − z1)).
pub fn unified_r(z1: f64, ka: f64, kb: f64) -> f64 {
    (ka + kb) * z1 / ((ka + z1) * (kb - z1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_rem_matches_mpmath() {
        // `scripts/ln_rem_reference.py`: k, w and R_k(w) correctly rounded,
        // k = 1..12, |w| from 1e-300 to 0.999 on both sides of 0, on both
        // sides of the switch at 1/2, and up to 1e6.
        let data = include_str!("../testdata/ln_rem_reference.txt");
        let mut count = 0;
        let mut worst = [0.0f64; 13];
        for line in data.lines() {
            let mut it = line.split(' ');
            let k: u32 = it.next().unwrap().parse().unwrap();
            let (w, r): (f64, f64) = (
                it.next().unwrap().parse().unwrap(),
                it.next().unwrap().parse().unwrap(),
            );
            let got = ln_rem(k, w);
            let ulps = ((got - r) / r).abs() / f64::EPSILON;
            worst[k as usize] = worst[k as usize].max(ulps);
            // k·2^(k−1) ulps lost at |w| = 1/2 by the recurrence, plus 4.
            let allowed = f64::from(k) * f64::from(1u32 << (k - 1)) + 4.0;
            assert!(
                ulps <= allowed,
                "R_{k}({w}) = {got:e}, reference {r:e}: {ulps:.1} ulps"
            );
            count += 1;
        }
        assert!(count > 1400, "{count} points");
        println!("worst error of R_k in ulps, k = 1..12: {:.1?}", &worst[1..]);
    }

    #[test]
    fn phi_matches_mpmath() {
        // `scripts/phi_reference.py`: x and φ(x) correctly rounded, from
        // 2⁻¹⁰⁵⁴ to 1.7e308, across every reduction boundary (densely where
        // the error is largest) and near −1.
        let data = include_str!("../testdata/phi_reference.txt");
        let (mut worst, mut at, mut count) = (0.0f64, 0.0, 0);
        for line in data.lines() {
            let mut it = line.split(' ').map(|v| v.parse::<f64>().unwrap());
            let (x, r) = (it.next().unwrap(), it.next().unwrap());
            count += 1;
            if r < f64::MIN_POSITIVE {
                // x² underflows: within the smallest subnormal.
                assert!((phi(x) - r).abs() <= 5e-324, "x = {x:e}");
                continue;
            }
            let e = (phi(x) - r).abs() / r;
            if e > worst {
                (worst, at) = (e, x);
            }
        }
        assert!(count > 8000, "{count} reference points");
        assert!(
            worst < 2.1e-15,
            "worst relative error {worst:e} at x = {at:e}"
        );
    }

    #[test]
    fn phi_pair_is_phi_in_each_lane() {
        let edges = [
            -1.0,
            -1.5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            0.0,
            -0.0,
        ];
        let xs: Vec<f64> = include_str!("../testdata/phi_reference.txt")
            .lines()
            .filter_map(|l| l.split(' ').next()?.parse().ok())
            .chain(edges)
            .collect();
        assert!(xs.len() > 3000);
        for (i, &a) in xs.iter().enumerate() {
            let b = xs[(7 * i + 3) % xs.len()];
            let [p, q] = phi_pair([a, b]);
            assert_eq!(p.to_bits(), phi(a).to_bits(), "a = {a:e}");
            assert_eq!(q.to_bits(), phi(b).to_bits(), "b = {b:e}");
        }
    }

    #[test]
    fn phi_outside_the_fast_range() {
        assert_eq!(phi(-1.0), f64::INFINITY);
        assert!(phi(-1.5).is_nan());
        assert!(phi(f64::NAN).is_nan());
        assert!(phi(f64::NEG_INFINITY).is_nan());
        assert_eq!(phi(f64::INFINITY), f64::INFINITY);
        for x in [1e300, 1e305, f64::MAX] {
            assert_eq!(phi(x), x - x.ln(), "x = {x:e}");
        }
    }

    #[test]
    fn phi_is_accurate_across_its_domain() {
        // Reference: the atanh series to 400 terms (|s| ≤ 0.82 on this range),
        // summed smallest term first.
        let reference = |x: f64| {
            let s = x / (2.0 + x);
            let tail: f64 = (1..400)
                .rev()
                .map(|k| s.powi(2 * k + 1) / f64::from(2 * k + 1))
                .sum();
            x * x / (2.0 + x) - 2.0 * tail
        };
        let mut worst = 0.0f64;
        for i in 0..=2000 {
            let x = -0.9 + 5.9 * f64::from(i) / 2000.0;
            if x == 0.0 {
                continue;
            }
            let r = reference(x);
            worst = worst.max((phi(x) - r).abs() / r);
        }
        assert!(worst < 2.5e-15, "worst relative error {worst:e}");
    }

    #[test]
    fn phi_series_is_accurate_for_tiny_arguments() {
        // φ(x) = x²/2 − x³/3 + x⁴/4 − …, summed smallest term first
        for &x in &[1e-3f64, -1e-3, 1e-8, -1e-8, 1e-160] {
            let series: f64 = (2..30).rev().map(|k| (-x).powi(k) / f64::from(k)).sum();
            assert!((phi(x) - series).abs() <= 1e-15 * series, "x = {x}");
        }
    }

    #[test]
    fn unified_v1_is_a_barrier_with_derivative_r() {
        let (ka, kb) = (0.21, 0.61);
        let h = 1e-6;
        for &z in &[-0.2, -0.1, 0.0, 0.3, 0.6] {
            let fd = (unified_v1(z + h, ka, kb) - unified_v1(z - h, ka, kb)) / (2.0 * h);
            assert!((fd - unified_r(z, ka, kb)).abs() < 1e-6 * (1.0 + fd.abs()));
        }
        assert!(unified_v1(-0.209999, ka, kb) > 5.0 * ka * 0.9);
        assert!(unified_v1(0.3, ka, kb) > 0.0 && unified_v1(-0.1, ka, kb) > 0.0);
    }
}
