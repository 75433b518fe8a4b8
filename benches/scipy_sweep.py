#!/usr/bin/env python3
"""The SciPy side of `cargo bench --bench sweep`: the same simulation of the
paper's example 1 (a) (unified law, x(0) = (-0.14, 1.5), kappa = (1, 1),
20 s) with `scipy.integrate.solve_ivp`, RK45 (Dormand-Prince 5(4), the
method blf uses) at rtol 1e-9 / atol 1e-12 with the solution on the 1 ms
grid, the law derived with SymPy and lambdified to NumPy as a SciPy user
would. Prints the median time of one simulation over `--runs` runs (default
9), simulations per second, and the peak |u| as a sanity check (blf:
119.157485686).

    pip install sympy scipy numpy
    python3 benches/scipy_sweep.py [--runs 9]
"""
import statistics
import sys
import time

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

ka, kb = sp.Rational(46, 100), sp.Rational(6, 100)
x1, x2, t = sp.symbols("x1 x2 t")
yd = sp.Rational(1, 5) + sp.Rational(3, 10) * sp.sin(t)
f1, g1 = x1**2 / 10, sp.Integer(1)
f2, g2 = x1 * x2 / 10 - x1 / 5, 1 + x1**2
kt = max(ka, kb) ** 2 / min(ka, kb)
z1 = x1 - yd
r = (ka + kb) * z1 / ((ka + z1) * (kb - z1))
alpha1 = (-f1 - kt * r + sp.diff(yd, t)) / g1
z2 = x2 - alpha1
alpha1_dot = sp.diff(alpha1, x1) * (f1 + g1 * x2) + sp.diff(alpha1, t)
u = (-f2 - g1 * r - z2 + alpha1_dot) / g2
u_f = sp.lambdify((t, x1, x2), u, "math")


def rhs(tt, x):
    uu = u_f(tt, x[0], x[1])
    return [0.1 * x[0] * x[0] + x[1], 0.1 * x[0] * x[1] - 0.2 * x[0] + (1 + x[0] ** 2) * uu]


grid = np.linspace(0.0, 20.0, 20001)


def once():
    sol = solve_ivp(rhs, (0.0, 20.0), [-0.14, 1.5], method="RK45", rtol=1e-9, atol=1e-12, t_eval=grid)
    return sol


runs = int(sys.argv[sys.argv.index("--runs") + 1]) if "--runs" in sys.argv else 9
times = []
for _ in range(runs):
    start = time.perf_counter()
    sol = once()
    times.append(time.perf_counter() - start)
peak = max(abs(u_f(tt, a, b)) for tt, a, b in zip(grid, sol.y[0], sol.y[1]))
med = statistics.median(times)
print(f"scipy solve_ivp RK45, example 1 (a), 20 s: median {med * 1e3:.1f} ms per simulation over {runs} runs "
      f"({1 / med:.2f} simulations/s, {sol.nfev} right-hand-side calls); peak |u| {peak:.9f}")
