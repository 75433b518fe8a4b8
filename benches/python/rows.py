#!/usr/bin/env python3
"""ns per row of a batched call from Python (issue 26, point 4): example 1's
unified law through the Python export (`blf export --lang python`), against
a NumPy loop that calls the exported C through ctypes row by row, and against
CasADi's Python function of the same law (benches/casadi/gen.py) mapped over
the batch.

    tests/python/run.sh                  # builds blf and installs the module `ex1`
    . target/python/venv/bin/activate
    pip install casadi
    python3 benches/python/rows.py [--rows 100000] [--rounds 7]

Each round times every contender once, in turn; the table gives the median
ns per row over the rounds and the median of the per-round ratios against
blf's batched call. The rows are inside the barrier, so every call returns
a value; the script checks that the three agree (bit for bit, blf against
the C; to 1e-12 of the largest value, CasADi, whose operations differ).
"""

import argparse
import ctypes
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benches" / "casadi"))

KAPPA, KA, KB = [2.0, 1.0], 0.5, 0.6


def rows(m, seed=7):
    rng = np.random.default_rng(seed)
    yd = rng.uniform(-0.3, 0.3, (m, 3))
    x = np.column_stack([yd[:, 0] + rng.uniform(-0.45, 0.55, m), rng.uniform(-0.4, 0.4, m)])
    return x, yd


def c_law(tmp):
    """The exported C of tests/python/plants.rs's ex1, as a shared library."""
    blf = os.environ.get("BLF_BIN", str(ROOT / "target" / "debug" / "blf"))
    subprocess.run([blf, "export", "--lang", "c", "--module", "ex1", "--out", tmp,
                    str(ROOT / "tests" / "python" / "plants.rs")], check=True, capture_output=True)
    lib = Path(tmp) / "libex1.so"
    subprocess.run(["cc", "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(lib),
                    str(Path(tmp) / "ex1.c"), "-lm"], check=True)
    c = ctypes.CDLL(str(lib))
    p = ctypes.POINTER(ctypes.c_double)
    c.ex1_unified_u.argtypes = [p, ctypes.c_double, ctypes.c_double, p, p, p]
    c.ex1_unified_u.restype = ctypes.c_int
    return c


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rows", type=int, default=100_000)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    import casadi as ca
    import ex1
    import gen

    m = args.rows
    x, yd = rows(m)
    law = ex1.Unified(KAPPA, KA, KB)
    with tempfile.TemporaryDirectory() as tmp:
        c = c_law(tmp)
        p = ctypes.POINTER(ctypes.c_double)
        kappa = (ctypes.c_double * 2)(*KAPPA)
        u_out = ctypes.c_double()

        def ctypes_loop(x, yd):
            out = np.empty(len(x))
            xs, yds = np.ascontiguousarray(x), np.ascontiguousarray(yd)
            for k in range(len(x)):
                status = c.ex1_unified_u(kappa, KA, KB, xs[k].ctypes.data_as(p), yds[k].ctypes.data_as(p),
                                         ctypes.byref(u_out))
                assert status == 0
                out[k] = u_out.value
            return out

        u_fn, full_fn = gen.law(2, gen.ex1)
        kt = max(KA, KB) ** 2 / min(KA, KB)  # the paper's kappa_tilde, as blf's default
        params = np.tile(np.array(KAPPA + [KA, KB, kt])[:, None], (1, m))
        inputs = ca.DM(np.vstack([x.T, yd.T, params]))
        u_map, full_map = u_fn.map(m), full_fn.map(m)

        # They agree before they are timed.
        u = law.u(x, yd)
        small = slice(0, 2000)
        assert np.array_equal(u[small].view(np.uint64), ctypes_loop(x[small], yd[small]).view(np.uint64))
        u_casadi = np.asarray(u_map(inputs)).ravel()
        # Relative to the largest |u|: u crosses zero, where the two orders of
        # operations cancel differently.
        scale = 1e-12 * np.abs(u).max()
        assert np.allclose(u_casadi, u, rtol=1e-12, atol=scale)
        full = np.asarray(full_map(inputs))
        control = law.control(x, yd)
        assert np.allclose(full[0], control["u"], rtol=1e-12, atol=scale)
        assert np.allclose(full[5], control["v"], rtol=1e-12, atol=1e-12 * control["v"].max())

        # The ctypes loop is timed on a tenth of the rows (it is ~100x slower).
        tenth = max(1, m // 10)
        contenders = {
            "blf u (batch)": (lambda: law.u(x, yd), m),
            "blf control (batch)": (lambda: law.control(x, yd), m),
            "C u through ctypes, a row at a time": (lambda: ctypes_loop(x[:tenth], yd[:tenth]), tenth),
            "CasADi u, Function.map": (lambda: u_map(inputs), m),
            "CasADi full, Function.map": (lambda: full_map(inputs), m),
        }
        times = {name: [] for name in contenders}
        for _ in range(args.rounds):
            for name, (call, count) in contenders.items():
                start = time.perf_counter()
                call()
                times[name].append((time.perf_counter() - start) / count * 1e9)
        base = {"u": times["blf u (batch)"], "control": times["blf control (batch)"]}
        print(f"{m} rows of example 1 (a), unified law, {args.rounds} rounds; numpy {np.__version__}, casadi {ca.__version__}\n")
        print("| call | ns per row (median) | against blf's batch (median of per-round ratios) |")
        print("|---|---|---|")
        for name, ns in times.items():
            against = base["control"] if "full" in name or "control" in name else base["u"]
            ratio = statistics.median(a / b for a, b in zip(ns, against))
            print(f"| {name} | {statistics.median(ns):.1f} | {ratio:.2f} |")


if __name__ == "__main__":
    main()
