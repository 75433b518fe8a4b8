#!/usr/bin/env python3
"""Independent derivation of blf's adaptive laws (tuning functions with the
unified barrier in step 1) with SymPy, for two plants; writes the law's
outputs at random points to tests/data/adaptive_sympy.json, which
`cargo test --test adaptive` compares with the generated laws (1e-12).

The design (Krstić, Kanellakopoulos & Kokotović; the barrier's slope r in
step 1), written here from the formulas, not from blf's compiler:

    f_i = f_i0 + phi_i^T theta,   Gamma = diag(gamma)
    alpha_1 = (-f_1(theta_hat) + yd' - kappa_1 kt r) / g_1,   tau_1 = r phi_1
    w_i = phi_i - sum_{j<i} d alpha_{i-1}/d x_j phi_j,   tau_i = tau_{i-1} + z_i w_i
    alpha_i = (-f_i(theta_hat) - c_i - kappa_i z_i
               + sum_{j<i} d alpha_{i-1}/d x_j (f_j(theta_hat) + g_j x_{j+1})
               + sum_m d alpha_{i-1}/d yd^(m) yd^(m+1)
               + d alpha_{i-1}/d theta_hat Gamma tau_i
               + sum_{k=2}^{i-1} z_k d alpha_{k-1}/d theta_hat Gamma w_i) / g_i
    c_2 = g_1 r, c_i = g_{i-1} z_{i-1};   u = alpha_n,   theta_hat' = Gamma tau_n
    V = ka phi(z1/ka) + kb phi(-z1/kb) + sum z_i^2/2,  V' = -kappa_1 kt r^2 - sum kappa_i z_i^2

    pip install sympy
    python3 scripts/crosscheck_adaptive.py [--out tests/data/adaptive_sympy.json]
"""
import json
import random
import sys

import sympy as sp

DIGITS = 40


def design(n, f, g, theta, xs, yds, theta_hat, kappa, gamma, ka, kb):
    """The adaptive unified law's symbolic outputs for f_i(x, theta), g_i(x)."""
    kt = max(ka, kb) ** 2 / min(ka, kb)
    sub = dict(zip(theta, theta_hat))
    f_hat = [fi.subs(sub) for fi in f]
    phi = [[sp.diff(fi, th) for th in theta] for fi in f]
    z1 = xs[0] - yds[0]
    r = (ka + kb) * z1 / ((ka + z1) * (kb - z1))
    alpha = [(-f_hat[0] + yds[1] - kappa[0] * kt * r) / g[0]]
    z = [z1]
    tau = [r * p for p in phi[0]]
    dalpha_dtheta = []  # d alpha_{k-1}/d theta_hat * Gamma, k = 2..i
    for i in range(2, n + 1):
        a_prev = alpha[-1]
        zi = xs[i - 1] - a_prev
        da_dx = [sp.diff(a_prev, xs[j]) for j in range(i - 1)]
        w = [phi[i - 1][q] - sum(da_dx[j] * phi[j][q] for j in range(i - 1)) for q in range(len(theta))]
        tau = [tau[q] + zi * w[q] for q in range(len(theta))]
        da_dth = [sp.diff(a_prev, theta_hat[q]) * gamma[q] for q in range(len(theta))]
        dalpha_dtheta.append(da_dth)
        known = sum(da_dx[j] * (f_hat[j] + g[j] * xs[j + 1]) for j in range(i - 1))
        known += sum(sp.diff(a_prev, yds[m]) * yds[m + 1] for m in range(i))
        extra = sum(da_dth[q] * tau[q] for q in range(len(theta)))
        for k in range(2, i):
            extra += z[k - 1] * sum(dalpha_dtheta[k - 2][q] * w[q] for q in range(len(theta)))
        cross = g[0] * r if i == 2 else g[i - 2] * z[-1]
        alpha.append((-f_hat[i - 1] - cross - kappa[i - 1] * zi + known + extra) / g[i - 1])
        z.append(zi)
    phi_fn = lambda s: s - sp.log(1 + s)
    v = ka * phi_fn(z1 / ka) + kb * phi_fn(-z1 / kb) + sum(zi**2 for zi in z[1:]) / 2
    v_dot = -kappa[0] * kt * r**2 - sum(kappa[i] * z[i] ** 2 for i in range(1, n))
    theta_hat_dot = [gamma[q] * tau[q] for q in range(len(theta))]
    return {"u": alpha[-1], "z": z, "alpha": alpha, "v": v, "v_dot": v_dot, "theta_hat_dot": theta_hat_dot}


def plant(name):
    """(n, f, g, theta) of blf_test_support::ex1_load! and adaptive3! (tests/adaptive.rs's `third`)."""
    if name == "ex1_load":
        x1, x2, d = sp.symbols("x1 x2 d")
        f = [x1 * x1 / 10, x1 * x2 / 10 - x1 / 5 + d]
        g = [sp.Integer(1), 1 + x1**2]
        return 2, [x1, x2], f, g, [d], {}
    if name == "third":
        x1, x2, x3, a, b = sp.symbols("x1 x2 x3 a b")
        c = sp.Rational(3, 2)
        f = [a * x1 * x1, b * sp.sin(x2) + c * x1 * x2, a * x2 * x3 - b * sp.cos(x1) + sp.tanh(x3)]
        g = [sp.Integer(1), c + x1 * x1, 2 + sp.tanh(x2)]
        # adapt(b, a): theta in that order; the known c = 1.5.
        return 3, [x1, x2, x3], f, g, [b, a], {"c": 1.5}
    raise ValueError(name)


def main():
    out = "tests/data/adaptive_sympy.json"
    if "--out" in sys.argv:
        out = sys.argv[sys.argv.index("--out") + 1]
    rng = random.Random(20261216)
    ka, kb = sp.Rational(1, 2), sp.Rational(2, 5)
    cases = []
    for name, kappa, gamma in [("ex1_load", [1, 2], [3]), ("third", [1, 2, sp.Rational(3, 2)], [2, sp.Rational(7, 10)])]:
        n, xs, f, g, theta, known = plant(name)
        yds = sp.symbols(f"yd0:{n + 1}")
        theta_hat = sp.symbols(f"theta_hat1:{len(theta) + 1}")
        law = design(n, f, g, theta, xs, yds, theta_hat, kappa, gamma, ka, kb)
        points = []
        for _ in range(25):
            yd = [rng.uniform(-0.1, 0.1)] + [rng.uniform(-1, 1) for _ in range(n)]
            z1 = rng.uniform(-0.6 * 0.5, 0.6 * 0.4)
            x = [yd[0] + z1] + [rng.uniform(-1, 1) for _ in range(n - 1)]
            th = [rng.uniform(-1.5, 1.5) for _ in theta]
            env = dict(zip(xs, x)) | dict(zip(yds, yd)) | dict(zip(theta_hat, th))
            value = lambda e: float(sp.N(e.subs(env), DIGITS))
            points.append({
                "x": x, "yd": yd, "theta_hat": th,
                "u": value(law["u"]), "z": [value(e) for e in law["z"]],
                "alpha": [value(e) for e in law["alpha"]], "v": value(law["v"]),
                "v_dot": value(law["v_dot"]), "theta_hat_dot": [value(e) for e in law["theta_hat_dot"]],
            })
        cases.append({
            "plant": name, "known": known, "ka": float(ka), "kb": float(kb),
            "kappa": [float(k) for k in kappa], "gamma": [float(y) for y in gamma], "points": points,
        })
    with open(out, "w") as fh:
        json.dump({"generator": "scripts/crosscheck_adaptive.py (SymPy %s)" % sp.__version__, "cases": cases}, fh, indent=1)
    print(f"wrote {sum(len(c['points']) for c in cases)} points of {len(cases)} plants to {out}")


if __name__ == "__main__":
    main()
