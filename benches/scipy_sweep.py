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
from pathlib import Path

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

# The law as the independent check derives it (SymPy, not blf's compiler).
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
from crosscheck_ex1 import t, u, x1, x2  # noqa: E402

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
