#!/usr/bin/env python3
"""Independent cross-check of the Tee–Ge–Tay 2009 (switched) cases of
`cargo run --release --example paper` (ex1a, ex1b_*, ex1c_*, ex2_*).

Kept out of CI because it needs Python with SymPy and SciPy. It does not use
blf's compiler or the example's CSV: the law is derived here with SymPy from
docs/method.md ("The Tee–Ge–Tay 2009 asymmetric BLF" and the backstepping
steps above it) and the closed loop is integrated with SciPy's DOP853.

The switch q(z1) = 1 if z1 > 0 else 0 has derivative 0, so on each side of
z1 = 0 the law is smooth: it is Tee's law with the single bound K = kb
(z1 > 0) or K = ka (z1 < 0). The law is derived once with K symbolic and
evaluated as two smooth laws. Each branch is integrated (rtol 1e-12,
atol 1e-14) up to a terminal event at z1 = x1 − yd(t) = 0; the run restarts
on the other branch from the event state. Runs of events closer than 1e-9 s
are reported as Zeno/sliding and stop that case. Every point of the grid
t = 0, 0.001, …, 20 is the dense output of the segment that contains it.

At start-up the script asserts, at random admissible points on both
branches of every case's gains and bounds, that V̇n computed by central
finite differences along the closed loop equals −κ1·z1^(2p−2) − Σ κi·zi².

Metrics as blf-runtime's `settling_time`: the first time after which |z1|
stays below f·Z on the grid, crossing interpolated linearly; Z = |z1(0)|, or
max |z1| over the grid when z1(0) = 0. Bands: the same with threshold = band.

    pip install sympy scipy numpy
    python3 scripts/crosscheck_tee.py [--json target/paper/summary.json]
"""
import argparse
import json
import math
import time

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

T_END = 20.0
GRID = np.linspace(0.0, T_END, 20001)
FRACTIONS = (1e-2, 1e-3, 1e-4)
BANDS = (1e-3, 1e-4)
RTOL, ATOL = 1e-12, 1e-14
ZENO_GAP, ZENO_RUN = 1e-9, 20
t, K = sp.Symbol("t"), sp.Symbol("K", positive=True)


class Law:
    """Tee's law for an n-th order strict-feedback plant, one branch (bound K)."""

    def __init__(self, n, f, g, yd, p):
        x = sp.symbols(f"x1:{n + 1}")
        kap = sp.symbols(f"kappa1:{n + 1}")
        f, g = [fi(*x) for fi in f], [gi(*x) for gi in g]

        def lie(a):  # full time derivative along the plant (a does not contain u)
            return sum(sp.diff(a, x[j]) * (f[j] + g[j] * x[j + 1]) for j in range(n - 1)) + sp.diff(a, t)

        z1 = x[0] - yd
        s = z1 ** (p - 1) / (K**p - z1**p)  # V1'(z1) on this branch
        z = [z1]
        alpha = [(-f[0] + sp.diff(yd, t) - kap[0] * (K**p - z1**p) * z1 ** (p - 1)) / g[0]]
        for i in range(1, n):
            z.append(x[i] - alpha[i - 1])
            cross = g[0] * s if i == 1 else g[i - 1] * z[i - 1]
            alpha.append((-f[i] + lie(alpha[i - 1]) - kap[i] * z[i] - cross) / g[i])
        u = alpha[-1]
        rhs = [f[i] + g[i] * x[i + 1] for i in range(n - 1)] + [f[-1] + g[-1] * u]
        v = sp.log(K**p / (K**p - z1**p)) / p + sum(zi**2 for zi in z[1:]) / 2
        vdot = -kap[0] * z1 ** (2 * p - 2) - sum(kap[i] * z[i] ** 2 for i in range(1, n))
        args = (t, *x, K, *kap)
        self.n = n
        self.rhs = sp.lambdify(args, rhs, "math", cse=True)
        self.u = sp.lambdify(args, u, "numpy", cse=True)
        self.v = sp.lambdify(args, v, "math", cse=True)
        self.vdot = sp.lambdify(args, vdot, "math", cse=True)
        self.yd = sp.lambdify(t, yd, "math")
        self.z1dot = sp.lambdify((t, *x), f[0] + g[0] * x[1] - sp.diff(yd, t), "math")


def check_identity(law, ka, kb, kap, rng, points=5, h=1e-5):
    """Assert V̇n (central differences along the closed loop) = −κ1 z1^(2p−2) − Σ κi zi²."""
    worst = 0.0
    for bound, sign in ((kb, 1.0), (ka, -1.0)):
        for _ in range(points):
            tt = rng.uniform(0.0, T_END)
            z1 = sign * rng.uniform(0.05, 0.9) * bound
            x = np.concatenate(([z1 + law.yd(tt)], rng.uniform(-1.0, 1.0, law.n - 1)))
            dx = np.array(law.rhs(tt, *x, bound, *kap))
            vp = law.v(tt + h, *(x + h * dx), bound, *kap)
            vm = law.v(tt - h, *(x - h * dx), bound, *kap)
            fd, exact = (vp - vm) / (2 * h), law.vdot(tt, *x, bound, *kap)
            err = abs(fd - exact) / (1.0 + abs(exact))
            assert err < 1e-5, f"V̇n identity fails: K={bound} t={tt} x={x}: fd {fd} vs {exact}"
            worst = max(worst, err)
    return worst


def simulate(law, x0, kap, ka, kb):
    """Switched closed loop on GRID; returns states, event count, Zeno time (or None)."""
    X = np.full((law.n, GRID.size), np.nan)
    t0, y0 = 0.0, np.array(x0, dtype=float)
    z10 = y0[0] - law.yd(t0)
    upper = z10 > 0 or (z10 == 0 and law.z1dot(t0, *y0) > 0)
    done, events, fast, zeno = -1, 0, 0, None
    while True:
        bound = kb if upper else ka

        def event(tt, y):
            return y[0] - law.yd(tt)

        event.terminal, event.direction = True, (-1 if upper else 1)
        sol = solve_ivp(lambda tt, y: law.rhs(tt, *y, bound, *kap), (t0, T_END), y0, method="DOP853",
                        rtol=RTOL, atol=ATOL, max_step=0.01, events=event, dense_output=True)
        if sol.status < 0:
            raise RuntimeError(f"solver failed at t = {sol.t[-1]}: {sol.message}")
        hi = int(np.searchsorted(GRID, sol.t[-1], side="right"))
        if hi > done + 1:
            X[:, done + 1:hi] = sol.sol(GRID[done + 1:hi])
            done = hi - 1
        if sol.status == 0:
            return X, events, zeno
        te, ye = sol.t_events[0][0], sol.y_events[0][0]
        events += 1
        fast = fast + 1 if te - t0 < ZENO_GAP else 0
        if fast >= ZENO_RUN:
            return X, events, te
        t0, y0, upper = te, ye, not upper


def settling(z, thr):
    """blf-runtime's settling_time on |z| with an absolute threshold."""
    if thr <= 0.0:
        return 0.0 if np.all(z == 0.0) else None
    idx = np.nonzero(z >= thr)[0]
    if idx.size == 0:
        return GRID[0]
    k = idx[-1]
    if k + 1 == z.size:
        return None
    return GRID[k] + (GRID[k + 1] - GRID[k]) * (z[k] - thr) / (z[k] - z[k + 1])


EX1 = Law(2, [lambda x1, x2: x1**2 / 10, lambda x1, x2: x1 * x2 / 10 - x1 / 5],
          [lambda x1, x2: sp.Integer(1), lambda x1, x2: 1 + x1**2],
          sp.Rational(1, 5) + sp.Rational(3, 10) * sp.sin(t), p=2)
EX2 = Law(3, [lambda x1, x2, x3: x1**2 * (1 - x1), lambda *x: sp.Integer(0), lambda *x: sp.Integer(0)],
          [lambda *x: sp.Integer(1)] * 3,
          -sp.Rational(1, 5) + sp.Rational(3, 10) * sp.sin(t) - sp.Rational(1, 2) * sp.cos(t), p=4)
CASES = ([("ex1a", EX1, (-0.14, 1.5), (1.0, 1.0), 0.46, 0.06)]
         + [(f"ex1b_{a}", EX1, (a, 1.5), (2.0, 2.0), 0.46, 0.06) for a in (-0.2, -0.08, 0.12, 0.24)]
         + [(f"ex1c_{a}", EX1, (a, 1.5), (2.0, 2.0), 0.06, 0.06) for a in (0.15, 0.2, 0.24)]
         + [(f"ex2_{a}", EX2, (a, 0.0, 0.0), (1.0, 1.0, 1.0), 0.21, 0.61) for a in (-0.8, -0.65, -0.26, -0.15)])


def fmt(v, w=9):
    return f"{'never':>{w}}" if v is None else f"{v:>{w}.4f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="the project's summary.json to compare with")
    args = ap.parse_args()
    start = time.time()
    rng = np.random.default_rng(2009)
    seen, worst = set(), 0.0
    for _, law, _, kap, ka, kb in CASES:
        if (id(law), kap, ka, kb) not in seen:
            seen.add((id(law), kap, ka, kb))
            worst = max(worst, check_identity(law, ka, kb, kap, rng))
    print(f"V̇n identity holds on both branches of {len(seen)} gain/bound sets (worst rel. err {worst:.1e})")
    head = (f"{'case':<11} {'Z':>8} {'Z from':>7} {'peak|u|':>10} {'t_peak':>7} {'s 1e-2':>9} {'s 1e-3':>9}"
            f" {'s 1e-4':>9} {'|z|<1e-3':>9} {'|z|<1e-4':>9} {'switch':>6}")
    print(head + "\n" + "-" * len(head))
    ours, notes = {}, []
    for cid, law, x0, kap, ka, kb in CASES:
        X, events, zeno = simulate(law, x0, kap, ka, kb)
        z1 = X[0] - np.array([law.yd(tt) for tt in GRID])
        u = law.u(GRID, *X, np.where(z1 > 0, kb, ka), *kap)
        az = np.abs(z1)
        zsrc = "|z1(0)|" if az[0] != 0.0 else "max|z1|"
        Z = az[0] if az[0] != 0.0 else float(np.nanmax(az))
        k = int(np.nanargmax(np.abs(u)))
        st = [settling(az, f * Z) for f in FRACTIONS]
        bd = [settling(az, b) for b in BANDS]
        ours[cid] = dict(peak=float(abs(u[k])), t_peak=GRID[k], settle=st, band=bd, z0=az[0],
                         lower=float(np.nanmin(z1 + ka)), upper=float(np.nanmin(kb - z1)))
        print(f"{cid:<11} {Z:>8.5f} {zsrc:>7} {abs(u[k]):>10.4f} {GRID[k]:>7.3f} "
              + " ".join(fmt(v) for v in st + bd) + f" {events:>6}")
        if zeno is not None:
            notes.append(f"{cid}: Zeno/sliding at t = {zeno:.9f} ({ZENO_RUN} events < {ZENO_GAP} s apart); "
                         "grid after it is NaN")
    for n in notes:
        print("NOTE", n)
    print(f"elapsed {time.time() - start:.1f} s")
    if args.json:
        compare(args.json, ours)


def compare(path, ours):
    with open(path) as fh:
        cases = [c for c in json.load(fh)["cases"] if c.get("design") == "tee2009"]
    print(f"\nvs {path} (tee2009 cases; relative difference project/ours − 1, '!!' above 2 %)")
    flagged = 0
    for c in cases:
        o = ours.get(c["id"])
        if o is None:
            continue
        items = [("peak_abs_u", o["peak"]), ("min_margin_lower", o["lower"]), ("min_margin_upper", o["upper"])]
        # Older builds left settling undefined (null) when z1(0) = 0; now it
        # is relative to max|z1| there, as here.
        if o["z0"] != 0.0 or c.get("settle_scale_is_max_abs_z1"):
            items += [(f"settle_{f:.0e}".replace("e-0", "e-"), s) for f, s in zip(FRACTIONS, o["settle"])]
        if "settle_abs_1e-3" in c:
            items += [(f"settle_abs_{b:.0e}".replace("e-0", "e-"), s) for b, s in zip(BANDS, o["band"])]
        cells = []
        for key, mine in items:
            theirs = c.get(key)
            if theirs is None or mine is None:
                bad = (theirs is None) != (mine is None)
                cells.append(f"{key} {fmt(theirs, 0)} vs {fmt(mine, 0)}{' !!' if bad else ''}")
            else:
                rel = theirs / mine - 1.0 if mine != 0 else math.inf
                bad = abs(rel) > 0.02
                cells.append(f"{key} {theirs:.4f} vs {mine:.4f} ({rel:+.2%}){' !!' if bad else ''}")
            flagged += bad
        if o["z0"] == 0.0 and not c.get("settle_scale_is_max_abs_z1"):
            cells.append("settling: n/a (z1(0) = 0, project leaves it undefined)")
        print(f"{c['id']:<11} " + "; ".join(cells))
    print(f"{flagged} value(s) differ by more than 2 %")


if __name__ == "__main__":
    main()
