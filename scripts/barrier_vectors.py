#!/usr/bin/env python3
"""Independent computer-algebra reference vectors for barrier-Lyapunov backstepping.

What it derives
---------------
For a strict-feedback plant of order n,

    x_i' = f_i(x_1..x_i) + g_i(x_1..x_i) x_{i+1}   (i < n),   x_n' = f_n + g_n u,

and a reference yd with derivatives yd0..ydn (independent symbols, d/dt yd_j = yd_{j+1}),
this script builds with sympy the backstepping errors and virtual controls

    z_1 = x_1 - yd0,   z_i = x_i - alpha_{i-1},
    alpha_1 = (-f_1 + yd1 - d_1) / g_1,
    alpha_i = (-f_i - g_{i-1} r_{i-1} q_i - d_i + alpha_{i-1}') / g_i,   u = alpha_n,

where alpha' is the total time derivative along the plant (sympy ``diff`` on the
unsimplified expressions).  Each step i carries a Lyapunov term V_i(z_i) with
r_i = dV_i/dz_i, q_i = z_i / r_i (smooth closed form) and damping d_i with
r_i d_i = W_i >= 0.  Steps in the barrier set S use the selected barrier law
("unified", "unified_tight", "sblf", "universal"); the other steps are quadratic.

The per-law closed forms of r, q, d, W are checked symbolically against V
(r == dV/dz, r q == z, r d == W).  At every sample point the identity

    dV/dt (total derivative of sum V_i along the closed loop, u plugged in) == -sum W_i

is checked in mpmath at 50 digits, in two ways: (a) from the sympy gradient of
V(x, yd) = sum V_i(z_i(x, yd)) and (b) as sum_i r_i z_i'.  The residual of (b),
relative to |sum W| + sum_i |r_i| (|x_i'| + |alpha_{i-1}'|) (the size of the
quantities summed), is recorded as max_rel_residual_identity.  Because at the
tiny-z points z_i' is a cancellation of O(1) terms, the plain relative residual
|lhs - rhs| / |sum W| is additionally checked after re-evaluating at 100 digits.
The script aborts if any of these exceeds 1e-40.

Sampling: barrier-step z_i ~ U(-0.95 a_i, 0.95 b_i) -- for "sblf" (symmetric,
k_i = min(a_i, b_i)) over (-0.95 k_i, 0.95 k_i), since V is undefined beyond k_i;
quadratic steps z_i ~ U(-1.5, 1.5).  Points 44..48 use barrier z_i ~ 1e-9 x bound,
point 49 has z_1 = 0 exactly (x_1 = yd0).

Inputs (x_i, yd_j) are rounded to IEEE doubles and the doubles are then treated
as exact: all outputs (z, alpha, u, V, Vdot, q, r) are 50-digit values for those
exact doubles, rounded to JSON floats (u is also given as a 30-digit string).

How to run
----------
From the repository root:

    python3 scripts/barrier_vectors.py

It (re)writes tests/data/barrier_<case>.json for the six cases deterministically
(random.Random(case_index) seeds the sampling) and prints, per case, the max
identity residual and the time taken.  Requires sympy and mpmath.
"""

import json
import os
import random
import sys
import time

import mpmath
import sympy as sp
from sympy import Rational as R

MP_DPS = 50
HI_DPS = 100  # precision of the extra plain-relative identity check
N_POINTS = 50
RESIDUAL_LIMIT = mpmath.mpf("1e-40")
SCHEMA = "blf-barrier-vectors/1"

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(ROOT, "tests", "data")

Z = sp.Symbol("Z", real=True)  # generic error variable for per-step forms


# --------------------------------------------------------------------------
# Per-step Lyapunov forms
# --------------------------------------------------------------------------
def step_forms(law, bounds, kappa):
    """Return dict with V, r, q, d, W as sympy expressions in Z.

    bounds is None for a quadratic step, else (a, b) exact rationals.
    """
    k_ = kappa
    if bounds is None:
        V = Z**2 / 2
        r = Z
        q = sp.Integer(1)
        d = k_ * Z
        W = k_ * Z**2
    else:
        a, b = bounds
        if law in ("unified", "unified_tight"):
            if law == "unified":
                kt = sp.Max(a, b) ** 2 / sp.Min(a, b)
            else:
                kt = (a + b) / 4
            kt = sp.nsimplify(kt)
            V = -a * sp.log(1 + Z / a) - b * sp.log(1 - Z / b)
            r = (a + b) * Z / ((a + Z) * (b - Z))
            q = (a + Z) * (b - Z) / (a + b)
            d = k_ * kt * r
            W = k_ * kt * r**2
        elif law == "sblf":
            kk = sp.Min(a, b)
            V = -sp.log(1 - Z**2 / kk**2) / 2
            r = Z / (kk**2 - Z**2)
            q = kk**2 - Z**2
            d = k_ * (kk**2 - Z**2) * Z
            W = k_ * Z**2
        elif law == "universal":
            s = a * b * Z / ((a + Z) * (b - Z))
            sprime = a * b * (a * b + Z**2) / ((a + Z) ** 2 * (b - Z) ** 2)
            V = s**2 / 2
            r = s * sprime
            q = (a + Z) ** 3 * (b - Z) ** 3 / (a**2 * b**2 * (a * b + Z**2))
            d = k_ * Z * (a + Z) * (b - Z) / (a * b + Z**2)  # = kappa s / s'
            W = k_ * s**2
            # closed form of s' checked against diff
            assert sp.simplify(sp.diff(s, Z) - sprime) == 0
            assert sp.simplify(d - k_ * s / sprime) == 0
        else:
            raise ValueError(law)
    # symbolic consistency of the closed forms
    assert sp.simplify(sp.diff(V, Z) - r) == 0, ("r != dV/dz", law, bounds)
    assert sp.simplify(r * q - Z) == 0, ("r q != z", law, bounds)
    assert sp.simplify(r * d - W) == 0, ("r d != W", law, bounds)
    assert q.subs(Z, 0) != 0
    return dict(V=V, r=r, q=q, d=d, W=W)


# --------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------
X = sp.symbols("x1:4", real=True)
x1, x2, x3 = X

PLANTS = {
    "P2": dict(
        n=2,
        f=[x1**2 / 10, x1 * x2 / 10 - x1 / 5],
        g=[sp.Integer(1), 1 + x1**2],
        b1=(R(23, 50), R(3, 50)),
        kappa=[sp.Integer(1), sp.Integer(1)],
    ),
    "P3": dict(
        n=3,
        f=[x1 / 2, sp.sin(x1) * x2 / 2, x1 * x2 * x3 / 5 - x3],
        g=[1 + x1**2 / 10, 2 + sp.cos(x1), 1 + x2**2 / 4],
        b1=(R(2, 5), R(3, 10)),
        kappa=[R(3, 2), sp.Integer(2), R(5, 2)],
    ),
}

CASES = [
    # (index/seed, name, plant, law, {step: (a, b)} for steps >= 2)
    (1, "p2_z2_unified", "P2", "unified", {2: (R(2), R(3, 2))}),
    (2, "p2_z2_sblf", "P2", "sblf", {2: (R(2), R(3, 2))}),
    (3, "p2_z2_universal", "P2", "universal", {2: (R(2), R(3, 2))}),
    (4, "p3_z2z3_unified", "P3", "unified", {2: (R(6, 5), R(4, 5)), 3: (R(3), R(5, 2))}),
    (5, "p3_z3_tight", "P3", "unified_tight", {3: (R(3), R(5, 2))}),
    (6, "p3_z2z3_universal", "P3", "universal", {2: (R(6, 5), R(4, 5)), 3: (R(3), R(5, 2))}),
]


# --------------------------------------------------------------------------
# Symbolic backstepping
# --------------------------------------------------------------------------
def build(plant, law, extra_bounds):
    n = plant["n"]
    xs = list(X[:n])
    yd = list(sp.symbols("yd0:%d" % (n + 1), real=True))
    f, g, kappa = plant["f"], plant["g"], plant["kappa"]
    bounds = {1: plant["b1"]}
    bounds.update(extra_bounds)
    steps = sorted(bounds)

    forms = [step_forms(law, bounds.get(i + 1), kappa[i]) for i in range(n)]

    def tdiff(expr):
        """Total time derivative along the plant, for expressions free of x_n."""
        assert not expr.has(xs[n - 1]), "tdiff needs u"
        out = sp.Integer(0)
        for j in range(n - 1):
            dj = sp.diff(expr, xs[j])
            if dj != 0:
                out += dj * (f[j] + g[j] * xs[j + 1])
        for j in range(n):
            dj = sp.diff(expr, yd[j])
            if dj != 0:
                out += dj * yd[j + 1]
        return out

    z, alpha, dalpha = [], [], []
    r_e, q_e, V_e, W_e = [], [], [], []
    for i in range(n):
        zi = xs[0] - yd[0] if i == 0 else xs[i] - alpha[i - 1]
        z.append(zi)
        F = {k: v.xreplace({Z: zi}) for k, v in forms[i].items()}
        r_e.append(F["r"])
        q_e.append(F["q"])
        V_e.append(F["V"])
        W_e.append(F["W"])
        if i == 0:
            ai = (-f[0] + yd[1] - F["d"]) / g[0]
        else:
            ai = (-f[i] - g[i - 1] * r_e[i - 1] * F["q"] - F["d"] + dalpha[i - 1]) / g[i]
        alpha.append(ai)
        if i < n - 1:
            dalpha.append(tdiff(ai))

    Vsum = sp.Add(*V_e)
    gradx = [sp.diff(Vsum, v) for v in xs]
    gradyd = [sp.diff(Vsum, v) for v in yd[:n]]
    assert not Vsum.has(yd[n])

    args = xs + yd
    lam = lambda exprs: sp.lambdify(args, exprs, modules="mpmath", cse=True)
    fn = dict(
        alpha_each=[lam(a) for a in alpha],
        main=lam(z + alpha + r_e + q_e + V_e + W_e + f + g + dalpha),
        grad=lam(gradx + gradyd),
    )
    # Domain actually enforced by the barrier: (-a, b) for the asymmetric laws;
    # the SBLF uses k = min(a, b) symmetrically, so its domain is (-k, k).
    if law == "sblf":
        domain = {i: (min(ab), min(ab)) for i, ab in bounds.items()}
    else:
        domain = dict(bounds)
    return dict(n=n, xs=xs, yd=yd, steps=steps, bounds=bounds, domain=domain,
                fn=fn, f=f, g=g, kappa=kappa)


# --------------------------------------------------------------------------
# Numerics
# --------------------------------------------------------------------------
def _identity(S, args):
    """Evaluate all outputs and both forms of dV/dt at the current mp precision."""
    n = S["n"]
    out = S["fn"]["main"](*args)
    k = 0

    def take(m):
        nonlocal k
        res = list(out[k:k + m])
        k += m
        return res

    z, alpha, r, q, V, W, f, g = (take(n) for _ in range(8))
    dalpha = take(n - 1)
    u = alpha[-1]
    X_ = args[:n]
    YD = args[n:]
    xdot = [f[j] + g[j] * (X_[j + 1] if j < n - 1 else u) for j in range(n)]
    # (a) grad of V(x, yd) = sum V_i(z_i(x, yd)) (sympy diff) dotted with the field
    grad = S["fn"]["grad"](*args)
    gx, gy = grad[:n], grad[n:]
    terms_a = [gx[j] * xdot[j] for j in range(n)] + [gy[j] * YD[j + 1] for j in range(n)]
    vdot_a = mpmath.fsum(terms_a)
    # (b) sum r_i z_i', total derivatives z_1' = x_1' - yd1, z_i' = x_i' - alpha_{i-1}'
    sub = [YD[1]] + [dalpha[i - 1] for i in range(1, n)]
    vdot_b = mpmath.fsum(r[i] * (xdot[i] - sub[i]) for i in range(n))
    rhs = -mpmath.fsum(W)
    assert all(w >= 0 for w in W)
    mag_a = mpmath.fsum([abs(t) for t in terms_a])
    mag_b = mpmath.fsum(abs(r[i]) * (abs(xdot[i]) + abs(sub[i])) for i in range(n))
    return dict(z=z, alpha=alpha, u=u, r=r, q=q, V=mpmath.fsum(V), vdot=rhs,
                vdot_a=vdot_a, vdot_b=vdot_b, mag_a=mag_a, mag_b=mag_b)


def evaluate(S, xv, ydv):
    """Outputs at MP_DPS digits plus identity residuals.

    res:      50-digit residual of sum r_i z_i' = -sum W_i, relative to
              |sum W| + sum_i |r_i| (|x_i'| + |alpha_{i-1}'|) (the size of the
              quantities actually summed; for tiny z the plain relative residual
              is limited by cancellation inside z_i', not by the formulas).
    res_grad: same for the grad-V form, relative to |sum W| + sum |terms|.
    res_hi:   plain relative residual |lhs - rhs| / |sum W| of both forms,
              re-evaluated at HI_DPS digits from the same exact double inputs.
    """
    args = [mpmath.mpf(v) for v in xv] + [mpmath.mpf(v) for v in ydv]
    ev = _identity(S, args)
    rhs = ev["vdot"]
    ev["res"] = abs(ev["vdot_b"] - rhs) / (abs(rhs) + ev["mag_b"])
    ev["res_grad"] = abs(ev["vdot_a"] - rhs) / (abs(rhs) + ev["mag_a"])
    with mpmath.workdps(HI_DPS):
        hi = _identity(S, args)
        ev["res_hi"] = max(abs(hi["vdot_a"] - hi["vdot"]),
                           abs(hi["vdot_b"] - hi["vdot"])) / abs(hi["vdot"])
        ev["res_hi"] = +ev["res_hi"]
    return ev


def sample_point(S, rng, kind):
    """kind: 'regular', 'tiny' (barrier z ~ 1e-9 * bound) or 'zero' (z1 = 0).

    Barrier-step z_i ~ U(-0.95 a_i, 0.95 b_i) over the law's domain (for "sblf"
    a_i = b_i = k_i = min(a_i, b_i)); quadratic steps z_i ~ U(-1.5, 1.5).
    """
    n = S["n"]
    while True:
        ydv = [rng.uniform(-0.3, 0.3)] + [rng.uniform(-1.0, 1.0) for _ in range(n)]
        xv = []
        for i in range(1, n + 1):
            bd = S["domain"].get(i)
            if bd is None:
                zi = rng.uniform(-1.5, 1.5)
            else:
                a, b = float(bd[0]), float(bd[1])
                sc = 1e-9 if kind == "tiny" else 0.95
                zi = rng.uniform(-sc * a, sc * b)
            if i == 1:
                xi = ydv[0] if kind == "zero" else float(mpmath.mpf(ydv[0]) + zi)
            else:
                args = [mpmath.mpf(v) for v in xv] + [mpmath.mpf(0)] * (n - len(xv)) \
                    + [mpmath.mpf(v) for v in ydv]
                ai = S["fn"]["alpha_each"][i - 2](*args)
                xi = float(ai + zi)
            xv.append(xi)
        ev = evaluate(S, xv, ydv)
        ok = True
        for i, bd in S["domain"].items():
            zi = ev["z"][i - 1]
            if not (-bd[0] < zi < bd[1]):
                ok = False
        if kind == "zero" and ev["z"][0] != 0:
            ok = False
        if ok:
            return xv, ydv, ev


def run_case(idx, name, plant_name, law, extra):
    t0 = time.time()
    plant = PLANTS[plant_name]
    S = build(plant, law, extra)
    n = S["n"]
    rng = random.Random(idx)
    kinds = ["regular"] * (N_POINTS - 6) + ["tiny"] * 5 + ["zero"]
    pts = []
    maxres = mpmath.mpf(0)
    maxres_grad = mpmath.mpf(0)
    maxres_hi = mpmath.mpf(0)
    for kind in kinds:
        xv, ydv, ev = sample_point(S, rng, kind)
        maxres = max(maxres, ev["res"])
        maxres_grad = max(maxres_grad, ev["res_grad"])
        maxres_hi = max(maxres_hi, ev["res_hi"])
        if max(ev["res"], ev["res_grad"], ev["res_hi"]) > RESIDUAL_LIMIT:
            sys.exit("FAIL %s: identity residual %s (grad-V form %s, plain relative at "
                     "%d digits %s) at x=%r yd=%r"
                     % (name, mpmath.nstr(ev["res"], 5), mpmath.nstr(ev["res_grad"], 5),
                        HI_DPS, mpmath.nstr(ev["res_hi"], 5), xv, ydv))
        pts.append({
            "x": xv,
            "yd": ydv,
            "z": [float(v) for v in ev["z"]],
            "alpha": [float(v) for v in ev["alpha"]],
            "u": float(ev["u"]),
            "u_str": mpmath.nstr(ev["u"], 30, strip_zeros=False),
            "v": float(ev["V"]),
            "v_dot": float(ev["vdot"]),
            "q": [float(v) for v in ev["q"]],
            "r": [float(v) for v in ev["r"]],
        })
    doc = {
        "schema": SCHEMA,
        "case": name,
        "law": law,
        "n": n,
        "f": [str(e) for e in S["f"]],
        "g": [str(e) for e in S["g"]],
        "barrier_steps": S["steps"],
        "bounds": [[float(S["bounds"][i][0]), float(S["bounds"][i][1])] for i in S["steps"]],
        "kappa": [float(k) for k in S["kappa"]],
        "generator": {
            "tool": "scripts/barrier_vectors.py",
            "mp_dps": MP_DPS,
            "seed": idx,
            "max_rel_residual_identity": float(maxres),
        },
        "points": pts,
    }
    path = os.path.join(OUT_DIR, "barrier_%s.json" % name)
    with open(path, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    dt = time.time() - t0
    print("%-18s max residual @%d digits: %s (grad-V form %s); plain relative @%d "
          "digits: %s; %.1f s -> %s"
          % (name, MP_DPS, mpmath.nstr(maxres, 3), mpmath.nstr(maxres_grad, 3), HI_DPS,
             mpmath.nstr(maxres_hi, 3), dt, os.path.relpath(path, ROOT)))
    sys.stdout.flush()


def main():
    mpmath.mp.dps = MP_DPS
    os.makedirs(OUT_DIR, exist_ok=True)
    t0 = time.time()
    for case in CASES:
        run_case(*case)
    print("total time %.1f s" % (time.time() - t0))


if __name__ == "__main__":
    main()
