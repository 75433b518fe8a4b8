#!/usr/bin/env python3
"""The coefficients of blf_runtime::barrier::phi and its reference values.

phi(x) = x - ln(1 + x) reduces 1 + x = 2^k * m with m in [0.75, 1.5) and
writes ln(m) = ln(1 + f) = f - f^2/2 + s*(f^2/2 + z*Q(z)), s = f/(2 + f),
z = s^2 <= 0.04. Q is fitted here (mpmath's Chebyshev interpolation, degree
7, relative error 3.9e-17 on [0, 0.0401]); the script prints the Rust
constants, replays the f64 algorithm in Python floats (the same IEEE
operations, in the same order), reports its worst relative error against
mpmath, and writes blf-runtime/testdata/phi_reference.txt: lines
`x phi(x)`, both the shortest decimal that round-trips, phi correctly
rounded, for the unit test.

    pip install mpmath && python3 scripts/phi_reference.py
"""
import math
import pathlib
import random
import struct

import mpmath as mp

mp.mp.dps = 60
Z_MAX = mp.mpf("0.0401")


def q_exact(z):
    """Q(z) = sum_j 2 z^j / (2j + 3), i.e. (2 atanh(s) - 2s) / (s z)."""
    if z == 0:
        return mp.mpf(2) / 3
    s = mp.sqrt(z)
    return (2 * mp.atanh(s) - 2 * s) / (s * z)


poly, err = mp.chebyfit(q_exact, [0, Z_MAX], 8, error=True)
Q = [float(c) for c in reversed(poly)]  # Q[0] + Q[1] z + ...


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def from_bits(b):
    return struct.unpack("<d", struct.pack("<Q", b))[0]


LN2 = mp.log(2)
# ln 2 with its low 11 bits cleared, so that k * LN2_HI is exact for |k| < 2048.
LN2_HI = from_bits(bits(float(LN2)) & ~((1 << 11) - 1))
LN2_LO = float(LN2 - LN2_HI)


def phi(x):
    """The f64 algorithm of blf_runtime::barrier::phi, operation for operation."""
    y = 1.0 + x
    if not (0.0 < y < 1e300):
        # phi(x) rounds to x from 1e300 on; +inf at -1; NaN below or for NaN.
        return x if y >= 1e300 else float("inf") if y == 0 else float("nan")
    k = ((bits(y) + 0x0008000000000000) >> 52) - 1023
    scale = from_bits((1023 - k) << 52)
    f = x * scale + (scale - 1.0)
    s = f / (2.0 + f)
    z = s * s
    hfsq = 0.5 * f * f
    z2 = z * z
    q = (Q[0] + Q[1] * z) + z2 * (Q[2] + Q[3] * z) + (z2 * z2) * (
        (Q[4] + Q[5] * z) + z2 * (Q[6] + Q[7] * z)
    )
    kf = float(k)
    return ((x - f) - kf * LN2_HI) + ((hfsq - kf * LN2_LO) - s * (hfsq + z * q))


def reference(x):
    """x - ln(1 + x) with enough digits for the cancellation near 0."""
    X = mp.mpf(x)
    with mp.workdps(130 + 2 * int(max(0, -mp.log10(abs(X))))):
        return +(X - mp.log1p(X))


def points():
    rng = random.Random(20261216)
    pts = [-1 + 2.0**-e for e in range(1, 53)]
    pts += [s * 2.0**-e for e in range(1, 1060, 9) for s in (1, -1) if s * 2.0**-e > -1]
    pts += [0.5, -0.25, math.sqrt(2) - 1, math.sqrt(0.5) - 1, 1e300, 1.7e308]
    pts += [math.nextafter(b, d) for b in (0.5, -0.25) for d in (-1, 1)]
    pts += [rng.uniform(-1, 1) for _ in range(1500)]
    pts += [rng.uniform(-0.3, 0.55) for _ in range(1500)]
    pts += [math.exp(rng.uniform(-700, 700)) for _ in range(500)]
    # Just outside k = 0, where x - f rounds for an odd last bit of x (the
    # worst cases): dense, odd last bits only.
    for lo, hi in ((-0.2505, -0.25), (-0.26, -0.2505), (0.5, 0.505)):
        pts += [from_bits(bits(rng.uniform(lo, hi)) | 1) for _ in range(1500)]
    return [p for p in pts if p > -1]


def main():
    print(f"Q fit: relative error {mp.nstr(err / Q[0], 3)}")
    print(f"const LN2_HI: f64 = {LN2_HI!r};\nconst LN2_LO: f64 = {LN2_LO!r};")
    print("const Q: [f64; 8] = [" + ", ".join(repr(c) for c in Q) + "];")
    worst, at, lines = 0.0, None, []
    for x in points():
        r = reference(x)
        rf = float(r)
        lines.append(f"{x!r} {rf!r}")
        if abs(r) >= 2.0**-1022:
            e = abs((mp.mpf(phi(x)) - r) / r)
            if e > worst:
                worst, at = e, x
    print(f"f64 algorithm: worst relative error {mp.nstr(worst, 3)} at x = {at!r}")
    out = pathlib.Path(__file__).resolve().parent.parent / "blf-runtime/testdata/phi_reference.txt"
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {len(lines)} points to {out}")


if __name__ == "__main__":
    main()
