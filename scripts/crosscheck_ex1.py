#!/usr/bin/env python3
"""Independent cross-check of `cargo run --release --example simulate`.

Derives the unified-ABLF law for the paper's example 1 with SymPy (not with
blf's compiler), integrates the closed loop with SciPy's DOP853 at
rtol = 1e-13, and prints the same metrics as the example (peak |u|, settling
times of |z1| to 1e-2, 1e-3, 1e-4 of |z1(0)| on a 1e-3 s grid, linear
interpolation of the crossing). With the example's CSV (--csv PATH) it also
reports the largest difference of z1(t) and u(t) on the common grid.

    pip install sympy scipy numpy
    python3 scripts/crosscheck_ex1.py [--csv target/simulate/ex1a_unified.csv]
"""
import sys

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

ka, kb, ky = sp.Rational(46, 100), sp.Rational(6, 100), 0.56
k1, k2 = 1, 1
x1, x2, t = sp.symbols("x1 x2 t")
yd = sp.Rational(1, 5) + sp.Rational(3, 10) * sp.sin(t)
f1, g1 = x1**2 / 10, sp.Integer(1)
f2, g2 = x1 * x2 / 10 - x1 / 5, 1 + x1**2
kt = max(ka, kb) ** 2 / min(ka, kb)
z1 = x1 - yd
r = (ka + kb) * z1 / ((ka + z1) * (kb - z1))
alpha1 = (-f1 - k1 * kt * r + sp.diff(yd, t)) / g1
z2 = x2 - alpha1
alpha1_dot = sp.diff(alpha1, x1) * (f1 + g1 * x2) + sp.diff(alpha1, t)
u = (-f2 - g1 * r - k2 * z2 + alpha1_dot) / g2
u_f = sp.lambdify((t, x1, x2), u, "numpy")
z1_f = sp.lambdify((t, x1), z1, "numpy")


def main():
    def rhs(tt, x):
        uu = u_f(tt, x[0], x[1])
        return [0.1 * x[0] * x[0] + x[1], 0.1 * x[0] * x[1] - 0.2 * x[0] + (1 + x[0] ** 2) * uu]

    grid = np.linspace(0.0, 20.0, 20001)
    sol = solve_ivp(rhs, (0.0, 20.0), [-0.14, 1.5], method="DOP853", rtol=1e-13, atol=1e-15, t_eval=grid)
    X = sol.y
    uu = u_f(grid, X[0], X[1])
    zz = z1_f(grid, X[0])
    k = int(np.argmax(np.abs(uu)))
    print(f"peak |u| {abs(uu[k]):.9f} at t = {grid[k]:.4f}")

    def settling(frac):
        z = np.abs(zz)
        thr = frac * z[0]
        idx = np.nonzero(z >= thr)[0]
        if len(idx) == 0:
            return grid[0]
        j = idx[-1]
        if j + 1 == len(z):
            return None
        return grid[j] + (grid[j + 1] - grid[j]) * (z[j] - thr) / (z[j] - z[j + 1])

    for frac in (1e-2, 1e-3, 1e-4):
        print(f"settle {frac:.0e}: {settling(frac):.9f} s")
    print(f"max |y| {np.max(np.abs(X[0])):.6f}, min margin -ka {np.min(zz + float(ka)):.6f}, kb {np.min(float(kb) - zz):.6f}")

    if "--csv" in sys.argv:
        path = sys.argv[sys.argv.index("--csv") + 1]
        data = np.genfromtxt(path, delimiter=",", names=True)
        zc = np.interp(grid, data["t"], data["z1"])
        uc = np.interp(grid, data["t"], data["u"])
        print(f"vs {path}: max |dz1| = {np.max(np.abs(zc - zz)):.3e}, max |du| / max|u| = {np.max(np.abs(uc - uu)) / np.max(np.abs(uu)):.3e}")


if __name__ == "__main__":
    main()
