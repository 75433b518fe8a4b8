#!/usr/bin/env python3
"""Independent high-precision reference values of the logarithm remainders R_k.

For an integer k >= 1 and real w > -1,

    R_k(w) = ( ln(1+w) - sum_{j=1}^{k-1} (-1)^(j+1) w^j / j ) / w^k,
    R_k(0) = (-1)^(k+1) / k                      (the limit),

so R_1(w) = ln(1+w)/w, R_2(w) = (ln(1+w) - w)/w^2, ..., and
R_k(w) = w R_{k+1}(w) + (-1)^(k+1)/k.  For |w| < 1 also
R_k(w) = sum_{j>=k} (-1)^(j+1) w^(j-k) / j.

Each value is computed twice with mpmath and the two must agree to 1e-100
relative (the script aborts otherwise):
  * directly from the definition, at mp.dps = 120 + (k+1)*max(0, -log10|w|)
    digits so that the cancellation of the k leading Taylor terms (about
    k*log10(1/|w|) digits) leaves >= 120 significant digits;
  * by a second independent route: the power series above for |w| <= 0.5
    (summed at dps 120 until the terms are below 1e-130 of the sum), and for
    |w| > 0.5 the direct formula again at dps 240.
The value is then rounded to the nearest double (round-to-nearest-even).
The inputs w are doubles and are used exactly (mpf(float) is exact).

Points, for every k = 1..12:
  0.0; +-1e-300, +-1e-30, +-1e-16;
  |w| log-spaced from 1e-12 to 0.999 (40 values, both signs);
  w log-spaced in [1, 1e6] (20 values);
  +-(0.5 - 2^-52 k'), +-(0.5 + 2^-52 k') for k' in {1, 1000}; +-0.49, +-0.51;
  -0.9, -0.99, -0.999999.
(The log-spaced abscissae are 10^e computed in mpmath and rounded to the
nearest double, so the point set does not depend on the platform's libm.)
Duplicates are removed and the w are sorted ascending within each k.

Output: blf-runtime/testdata/ln_rem_reference.txt, one line per point,
`k w value`, single spaces, w and value printed as repr(float) (the shortest
decimal that round-trips).  No header: every line is three numbers.

    pip install mpmath && python3 scripts/ln_rem_reference.py   (from the repo root)
"""
import pathlib
import sys

import mpmath as mp
from mpmath.libmp.libmpf import to_float

BASE_DPS = 120
K_MAX = 12
OUT = pathlib.Path(__file__).resolve().parent.parent / "blf-runtime" / "testdata" / "ln_rem_reference.txt"


def to_double(x):
    """Round an mpf to the nearest double (ties to even); raise on overflow."""
    return to_float(mp.mpf(x)._mpf_, strict=True, rnd="n")


def logspace(lo_exp, hi_exp, n):
    """n doubles 10^e, e equally spaced in [lo_exp, hi_exp] (mpmath, rounded)."""
    with mp.workdps(50):
        lo, hi = mp.mpf(lo_exp), mp.mpf(hi_exp)
        return [to_double(mp.power(10, lo + (hi - lo) * i / (n - 1))) for i in range(n)]


def points():
    ws = [0.0]
    for v in (1e-300, 1e-30, 1e-16):
        ws += [v, -v]
    with mp.workdps(50):
        hi_exp = mp.log10(mp.mpf("0.999"))
    mags = logspace(-12, hi_exp, 40)
    mags[-1] = 0.999  # pin the end point exactly
    ws += mags + [-m for m in mags]
    ws += logspace(0, 6, 20)
    eps = 2.0 ** -52
    for kp in (1, 1000):
        for v in (0.5 - eps * kp, 0.5 + eps * kp):
            ws += [v, -v]
    ws += [0.49, -0.49, 0.51, -0.51, -0.9, -0.99, -0.999999]
    assert all(w > -1.0 for w in ws)
    return sorted(set(ws))


def r_direct(k, w, dps=None):
    if w == 0:
        return mp.mpf((-1) ** (k + 1)) / k
    wm = mp.mpf(w)
    if dps is None:
        extra = 0
        if abs(w) < 1:
            with mp.workdps(30):
                extra = int(mp.ceil(-mp.log10(abs(wm)))) + 1
        dps = BASE_DPS + (k + 1) * extra + 10
    with mp.workdps(dps):
        wm = mp.mpf(w)
        s = mp.log1p(wm)
        p = mp.mpf(1)
        for j in range(1, k):
            p *= wm
            s -= (-1) ** (j + 1) * p / j
        return +(s / wm ** k)


def r_series(k, w):
    with mp.workdps(BASE_DPS + 10):
        wm = mp.mpf(w)
        total = mp.mpf(0)
        p = mp.mpf(1)
        j = k
        tiny = mp.mpf(10) ** -(BASE_DPS + 10)
        while True:
            term = (-1) ** (j + 1) * p / j
            total += term
            if abs(term) <= tiny * abs(total):
                break
            p *= wm
            j += 1
            if j > 10000:
                raise RuntimeError("series did not converge")
        return +total


def main():
    ws = points()
    lines = []
    worst = mp.mpf(0)
    with mp.workdps(BASE_DPS):
        for k in range(1, K_MAX + 1):
            for w in ws:
                v = r_direct(k, w)
                if w == 0:
                    chk = mp.mpf((-1) ** (k + 1)) / k
                elif abs(w) <= 0.5:
                    chk = r_series(k, w)
                else:
                    chk = r_direct(k, w, dps=2 * BASE_DPS)
                rel = abs(v - chk) / abs(chk)
                worst = max(worst, rel)
                if rel > mp.mpf(10) ** -100:
                    sys.exit(f"MISMATCH k={k} w={w!r}: rel {mp.nstr(rel, 5)}")
                lines.append(f"{k} {w!r} {to_double(v)!r}")
        # recurrence sanity check R_k = w R_{k+1} + (-1)^(k+1)/k at a few points
        for w in (1e-16, -0.3, 0.5, 0.999, 17.0):
            for k in range(1, K_MAX):
                lhs = r_direct(k, w)
                rhs = mp.mpf(w) * r_direct(k + 1, w) + mp.mpf((-1) ** (k + 1)) / k
                if abs(lhs - rhs) > mp.mpf(10) ** -100 * abs(lhs):
                    sys.exit(f"RECURRENCE FAIL k={k} w={w!r}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"{len(ws)} abscissae x {K_MAX} orders = {len(lines)} lines -> {OUT}")
    print(f"max relative disagreement between the two evaluations: {mp.nstr(worst, 5)}")


if __name__ == "__main__":
    main()
