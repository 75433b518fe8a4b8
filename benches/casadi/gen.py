#!/usr/bin/env python3
"""Generates CasADi C code for the same unified-ABLF laws that
`benches/eval.rs` times, for the side-by-side bench `benches/casadi.rs`.

    pip install casadi
    python3 benches/casadi/gen.py        # writes benches/casadi/generated/*.c
    python3 benches/casadi/gen.py --count 10 12 14   # op counts only, at those orders
    python3 benches/casadi/gen.py --count 16 --cse-steps   # the same, CSE before each jtimes
    cargo bench --bench casadi           # compiles them (cc, -O3 -march=native) and times both

CasADi 3.8 SX, the Lie derivative of each alpha as one `jtimes` over the
stacked state [x; yd] along the plant (d/dt x_j = f_j + g_j x_(j+1),
d/dt yd^(m) = yd^(m+1)), gains and bounds as run-time inputs, `cse=True`.
Two separate `jtimes` (over x and over yd) would each carry their own
tangents and grow about 3x per order instead of 2x (54 462 ops at n = 8
instead of 5 929). Inputs in one vector:
[x_1..x_n, yd_0..yd_n, kappa_1..kappa_n, ka, kb, kappa_tilde]. Two
functions a plant: `casadi_<plant>` returns u (against blf's `u`),
`casadi_<plant>_full` returns what blf's `control` does, in one vector
[u, z_1..z_n, alpha_1..alpha_n, V_n, dV_n/dt] (against `control`).
The adaptive laws of blf_test_support::adaptive_family! (`adapt(a, b)`,
unknowns in f_n at n = 2, 4, 6, 8; in f1 at n = 4) likewise, with theta_hat
and gamma appended to the inputs and theta_hat_dot to the full outputs.
"""
import os
import sys

import casadi as ca

HERE = os.path.dirname(os.path.abspath(__file__))


def ex1(x, _theta=()):
    return [0.1 * x[0] ** 2, 0.1 * x[0] * x[1] - 0.2 * x[0]], [1, 1 + x[0] ** 2]


def ex2(x, _theta=()):
    return [x[0] ** 2 * (1 - x[0]), 0, 0], [1, 1, 1]


def family(n):
    def plant(x, _theta=()):
        f = [0.1 * x[0] ** 2] + [0.1 * x[i] * x[0] + ca.sin(x[i - 1]) for i in range(1, n)]
        g = [1 + x[0] ** 2 / (i + 2) for i in range(n)]
        return f, g

    return plant


def adaptive_family(n, unknowns_in_f1=False):
    """blf_test_support::adaptive_family!: the family with a*x1 + b*cos(x1)
    added to f_n (or to f1), theta = [a, b] (`adapt(a, b)`)."""
    base = family(n)

    def plant(x, theta):
        f, g = base(x)
        k = 0 if unknowns_in_f1 else n - 1
        f[k] = f[k] + theta[0] * x[0] + theta[1] * ca.cos(x[0])
        return f, g

    return plant


def law(n, plant, q=0, cse_steps=False):
    """The unified law; with q unknowns (plant(x, theta) linear in theta) the
    adaptive law by tuning functions (Krstic, Kanellakopoulos & Kokotovic;
    the formulas of scripts/crosscheck_adaptive.py): each Lie derivative one
    `jtimes` along the plant with theta_hat held constant, each w_i one
    `jtimes` along the regressor. Inputs
    [x, yd, kappa, ka, kb, kappa_tilde, theta_hat (q), gamma (q)]; the full
    function returns [u, z, alpha, V_n, dV_n/dt, theta_hat_dot (q)].
    With `cse_steps`, each alpha is passed through `ca.cse` before it is
    differentiated: the graph the final CSE sees is then far smaller (n = 14
    builds in 25 s instead of 851 s) and its op count a little lower."""
    x = ca.SX.sym("x", n)
    yd = ca.SX.sym("yd", n + 1)
    kappa = ca.SX.sym("kappa", n)
    ka, kb, kt = ca.SX.sym("ka"), ca.SX.sym("kb"), ca.SX.sym("kt")
    th = ca.SX.sym("theta_hat", q)
    gamma = ca.SX.sym("gamma", q)
    f, g = plant([x[i] for i in range(n)], [th[j] for j in range(q)])
    f = [ca.SX(v) if not isinstance(v, ca.SX) else v for v in f]
    g = [ca.SX(v) if not isinstance(v, ca.SX) else v for v in g]
    # The regressor phi_i = df_i/dtheta (f is linear in theta).
    phi = [[ca.jacobian(f[i], th[j]) for j in range(q)] for i in range(n)]
    # Lie derivative direction: dx_j = f_j + g_j x_(j+1) (x_(n+1) never needed), dyd_m = yd_(m+1).
    dx = ca.vertcat(*[f[j] + g[j] * x[j + 1] for j in range(n - 1)], ca.SX(0))
    dyd = ca.vertcat(*[yd[m + 1] for m in range(n)], ca.SX(0))
    state, state_dot = ca.vertcat(x, yd), ca.vertcat(dx, dyd)
    z1 = x[0] - yd[0]
    r = (ka + kb) * z1 / ((ka + z1) * (kb - z1))
    alpha = (-f[0] - kappa[0] * kt * r + yd[1]) / g[0]
    zs, alphas = [z1], [alpha]
    tau = [r * phi[0][j] for j in range(q)]

    def jtimes(expr, arg, direction):
        return ca.jtimes(ca.cse(expr) if cse_steps else expr, arg, direction)

    dalpha_dtheta = []
    for i in range(1, n):
        zi = x[i] - alpha
        num = -f[i] - g[i - 1] * (r if i == 1 else zs[-1]) - kappa[i] * zi
        num += jtimes(alpha, state, state_dot)
        if q:
            w = []
            for j in range(q):
                field = ca.vertcat(*[phi[k][j] if k < i else ca.SX(0) for k in range(n)])
                w.append(phi[i][j] - jtimes(alpha, x, field))
            tau = [tau[j] + zi * w[j] for j in range(q)]
            da_dth = [ca.jacobian(alpha, th[j]) * gamma[j] for j in range(q)]
            dalpha_dtheta.append(da_dth)
            extra = sum(da_dth[j] * tau[j] for j in range(q))
            for k in range(1, i):
                extra += zs[k] * sum(dalpha_dtheta[k - 1][j] * w[j] for j in range(q))
            num += extra
        alpha = num / g[i]
        zs.append(zi)
        alphas.append(alpha)
    inputs = ca.vertcat(x, yd, kappa, ka, kb, kt, th, gamma)
    u = ca.Function("law", [inputs], [alpha], {"cse": True})
    # What blf's `control` returns: u, every z and alpha, Vn and its closed-loop
    # derivative -kappa1*kt*r^2 - sum kappa_i z_i^2, and theta_hat'.
    v = ka * ca.log(ka / (ka + z1)) + kb * ca.log(kb / (kb - z1)) + sum(zi**2 / 2 for zi in zs[1:])
    v_dot = -kappa[0] * kt * r**2 - sum(kappa[i] * zs[i] ** 2 for i in range(1, n))
    theta_hat_dot = [gamma[j] * tau[j] for j in range(q)]
    out = ca.vertcat(alpha, *zs, *alphas, v, v_dot, *theta_hat_dot)
    full = ca.Function("full", [inputs], [out], {"cse": True})
    return u, full


def arithmetic_ops(fn):
    """+ - * / and calls: every instruction except inputs, outputs, constants and copies."""
    skip = {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_ASSIGN, ca.OP_PARAMETER}
    return sum(1 for k in range(fn.n_instructions()) if fn.instruction_id(k) not in skip)


def count(orders, cse_steps):
    """`--count N ... [--cse-steps]`: CasADi's op counts (and build times)
    of the family's u and full functions at those orders, without
    generating C."""
    import time

    for n in orders:
        start = time.perf_counter()
        u, full = law(n, family(n), cse_steps=cse_steps)
        u_ops, full_ops = arithmetic_ops(u), arithmetic_ops(full)
        print(f"family{n}: u {u_ops} ops, full {full_ops} ops, built in {time.perf_counter() - start:.1f} s", flush=True)
    return 0


def main():
    if "--count" in sys.argv:
        args = sys.argv[sys.argv.index("--count") + 1:]
        return count([int(a) for a in args if a != "--cse-steps"], "--cse-steps" in args)
    out = os.path.join(HERE, "generated")
    os.makedirs(out, exist_ok=True)
    plants = {"ex1": (2, ex1), "ex2": (3, ex2)}
    for n in (4, 6, 8):
        plants[f"family{n}"] = (n, family(n))
    laws = {name: (n, law(n, plant)) for name, (n, plant) in plants.items()}
    for n in (2, 4, 6, 8):
        laws[f"adaptive{n}"] = (n, law(n, adaptive_family(n), q=2))
    laws["unmatched4"] = (4, law(4, adaptive_family(4, unknowns_in_f1=True), q=2))
    for name, (n, fns) in laws.items():
        for suffix, fn in zip(("", "_full"), fns):
            fname = f"casadi_{name}{suffix}"
            fn = ca.Function(fname, fn.sx_in(), fn.call(fn.sx_in()), {"cse": True})
            ops = arithmetic_ops(fn)
            cwd = os.getcwd()
            os.chdir(out)
            fn.generate(f"{fname}.c", {"with_header": False, "casadi_real": "double"})
            os.chdir(cwd)
            print(f"{fname}: n = {n}, {ops} ops (+-*/ and calls), {fn.nnz_in()} inputs, {fn.nnz_out()} outputs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
