#!/usr/bin/env python3
"""Independent high-precision reference values of T, q and r for a moving
unified barrier.

Definitions (bounds a > 0, b > 0 with time derivatives a' = da, b' = db,
z in (-a, b)):

    V(z, a, b) = -a ln(1 + z/a) - b ln(1 - z/b)
    r = dV/dz  = (a+b) z / ((a+z)(b-z))
    q = z / r  = (a+z)(b-z) / (a+b)
    T = (dV/da * a' + dV/db * b') / r        (T -> 0 as z -> 0; T = 0 at z = 0)

Direct evaluation ("the definition"): exact partial derivatives of V,

    dV/da = -ln(1 + z/a) + z/(a+z),     dV/db = -ln(1 - z/b) - z/(b-z),

which are O(z^2) and so lose ~2 log10(bound/|z|) digits to cancellation; they
are evaluated at mp.dps = 120 + 2*ceil(log10(bound/|z|)) + 20, and
cross-checked against mpmath's numerical differentiation mp.diff of V itself
(at yet higher precision) at every point, and dV/dz against r likewise.

Closed form the project is expected to use (verified here against the direct
definition; the script aborts if the relative difference exceeds 1e-90):
with phi(w) = w - ln(1+w) and chi(w) = phi(w)/w^2 = -R_2(w),

    dV/da = -phi(-z/(a+z)),     dV/db = -phi(z/(b-z)),
    T = z/(a+b) * ( -a' (b-z)/(a+z) * chi(-z/(a+z))
                    - b' (a+z)/(b-z) * chi(z/(b-z)) ).

(chi is evaluated by its power series sum_{j>=2} (-1)^j w^(j-2)/j for
|w| <= 0.5 and directly at raised precision otherwise, so the closed form
shares no code with the direct route.)

It also checks the time-derivative identity: for one (a, b, a', b') and a few
z, dV/da a' + dV/db b' = d/dt V(z, a + a' t, b + b' t) at t = 0 (mp.diff),
and T r equals the same number.

Point set: (a, b, a', b') in
    (0.46, 0.06, 0.3, -0.2), (0.5, 0.5, -1.0, 2.0), (2.0, 0.01, 0.0, 5.0),
    (0.05, 3.0, -0.7, 0.0), (1.0, 1.0, 1e-3, -1e-3);
for each, with m log-spaced in [1e-12, 0.99] (25 values; 10^e computed in
mpmath and rounded to a double, end point pinned to 0.99), z = -m*a and
z = +m*b (the product rounded to a double in IEEE arithmetic) and z = 0;
5 x 51 = 255 points, z ascending within each parameter set.  All inputs are
used exactly as the stored doubles; all outputs are the high-precision values
rounded to the nearest double.

Output: tests/data/moving_bounds_tq.json

    pip install mpmath && python3 scripts/moving_bounds_reference.py   (from the repo root)
"""
import json
import pathlib
import sys

import mpmath as mp
from mpmath.libmp.libmpf import to_float

MP_DPS = 120
TOL = mp.mpf(10) ** -90
OUT = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "moving_bounds_tq.json"

PARAMS = [
    (0.46, 0.06, 0.3, -0.2),
    (0.5, 0.5, -1.0, 2.0),
    (2.0, 0.01, 0.0, 5.0),
    (0.05, 3.0, -0.7, 0.0),
    (1.0, 1.0, 1e-3, -1e-3),
]


def to_double(x):
    """Round an mpf to the nearest double (ties to even); raise on overflow."""
    return to_float(mp.mpf(x)._mpf_, strict=True, rnd="n")


def logspace(lo, hi, n):
    with mp.workdps(50):
        le, he = mp.log10(mp.mpf(lo)), mp.log10(mp.mpf(hi))
        out = [to_double(mp.power(10, le + (he - le) * i / (n - 1))) for i in range(n)]
    out[0], out[-1] = lo, hi
    return out


def work_dps(z, a, b):
    """Precision that survives the O(z^2) cancellation."""
    if z == 0:
        return MP_DPS + 20
    with mp.workdps(30):
        bound = a if z < 0 else b
        lost = int(mp.ceil(mp.log10(mp.mpf(bound) / abs(mp.mpf(z)))))
    return MP_DPS + 2 * max(lost, 0) + 20


def V(z, a, b):
    return -a * mp.log1p(z / a) - b * mp.log1p(-z / b)


def direct(a, b, da, db, z):
    """T, q, r, dV/da, dV/db from the definition (exact derivatives)."""
    with mp.workdps(work_dps(z, a, b)):
        a, b, da, db, z = map(mp.mpf, (a, b, da, db, z))
        r = (a + b) * z / ((a + z) * (b - z))
        q = (a + z) * (b - z) / (a + b)
        dva = -mp.log1p(z / a) + z / (a + z)
        dvb = -mp.log1p(-z / b) - z / (b - z)
        t = mp.mpf(0) if z == 0 else (dva * da + dvb * db) / r
        return tuple(+x for x in (t, q, r, dva, dvb))


def chi(w):
    """chi(w) = (w - ln(1+w))/w^2, independently of direct()."""
    if w == 0:
        return mp.mpf(1) / 2
    if abs(w) <= 0.5:
        tiny = mp.mpf(10) ** -(mp.mp.dps + 5)
        total, p, j = mp.mpf(0), mp.mpf(1), 2
        while True:
            term = (-1) ** j * p / j
            total += term
            if abs(term) <= tiny * abs(total):
                return total
            p *= w
            j += 1
    with mp.workdps(mp.mp.dps + 20):
        return (w - mp.log(1 + w)) / w ** 2


def closed_form(a, b, da, db, z):
    with mp.workdps(MP_DPS + 30):
        a, b, da, db, z = map(mp.mpf, (a, b, da, db, z))
        wa, wb = -z / (a + z), z / (b - z)
        ca, cb = chi(wa), chi(wb)
        dva, dvb = -ca * wa ** 2, -cb * wb ** 2  # -phi(w) = -chi(w) w^2
        t = z / (a + b) * (-da * (b - z) / (a + z) * ca - db * (a + z) / (b - z) * cb)
        return +t, +dva, +dvb


def rel(x, y):
    if x == y:
        return mp.mpf(0)
    return abs(x - y) / max(abs(x), abs(y))


def check(name, x, y, tol, ctx):
    e = rel(x, y)
    if e > tol:
        sys.exit(f"FAIL {name} at {ctx}: {mp.nstr(x, 20)} vs {mp.nstr(y, 20)} (rel {mp.nstr(e, 5)})")
    return e


def main():
    mp.mp.dps = MP_DPS
    ms = logspace(1e-12, 0.99, 25)
    points = []
    worst_cf = mp.mpf(0)     # closed form vs definition (T, dV/da, dV/db)
    worst_diff = mp.mpf(0)   # mp.diff vs exact derivatives (dV/da, dV/db, r)
    for (a, b, da, db) in PARAMS:
        zs = [-m * a for m in reversed(ms)] + [0.0] + [m * b for m in ms]
        assert all(-a < z < b for z in zs)
        for z in zs:
            ctx = f"a={a!r} b={b!r} da={da!r} db={db!r} z={z!r}"
            t, q, r, dva, dvb = direct(a, b, da, db, z)
            tc, dvac, dvbc = closed_form(a, b, da, db, z)
            for name, x, y in (("T", t, tc), ("dV/da", dva, dvac), ("dV/db", dvb, dvbc)):
                worst_cf = max(worst_cf, check("closed form " + name, x, y, TOL, ctx))
            # numerical differentiation of V itself, at raised precision
            with mp.workdps(work_dps(z, a, b) + 60):
                A, B, Z = mp.mpf(a), mp.mpf(b), mp.mpf(z)
                nva = mp.diff(lambda s: V(Z, s, B), A)
                nvb = mp.diff(lambda s: V(Z, A, s), B)
                nr = mp.diff(lambda s: V(s, A, B), Z)
            for name, x, y in (("dV/da", dva, nva), ("dV/db", dvb, nvb), ("r", r, nr)):
                if x == 0 and abs(y) < mp.mpf(10) ** -(MP_DPS + 20):
                    continue  # z = 0: exact zero vs numerical noise
                worst_diff = max(worst_diff, check("mp.diff " + name, x, y, TOL, ctx))
            pt = {"a": a, "b": b, "da": da, "db": db, "z": z,
                  "T": to_double(t), "q": to_double(q), "r": to_double(r)}
            if z == 0:
                assert pt["T"] == 0.0 and pt["r"] == 0.0
                pt["T"], pt["r"] = 0.0, 0.0  # no -0.0
            points.append(pt)

    # time-derivative identity: dV/da a' + dV/db b' = d/dt V(z, a + a't, b + b't)|_{t=0} = T r
    a, b, da, db = PARAMS[0]
    print(f"time-derivative identity, (a, b, a', b') = {(a, b, da, db)}:")
    worst_id = mp.mpf(0)
    for z in (-0.4, -0.1, -1e-3, 1e-6, 0.02, 0.05):
        t, q, r, dva, dvb = direct(a, b, da, db, z)
        with mp.workdps(work_dps(z, a, b) + 60):
            A, B, DA, DB, Z = map(mp.mpf, (a, b, da, db, z))
            vt = mp.diff(lambda s: V(Z, A + DA * s, B + DB * s), 0)
            lhs = dva * da + dvb * db
            tr = t * r
        e1 = check("dV/dt identity", lhs, vt, TOL, f"z={z!r}")
        e2 = check("T r identity", tr, vt, TOL, f"z={z!r}")
        worst_id = max(worst_id, e1, e2)
        print(f"  z={z!r:>8}: dV/dt = {mp.nstr(vt, 25)}  rel(partials) {mp.nstr(e1, 3)}  rel(T r) {mp.nstr(e2, 3)}")

    doc = {
        "schema": "blf-moving-bounds/1",
        "generator": {"tool": "scripts/moving_bounds_reference.py", "mp_dps": MP_DPS},
        "points": points,
    }
    body = ",\n".join("  " + json.dumps(p, allow_nan=False) for p in points)
    text = (
        "{\n"
        f' "schema": {json.dumps(doc["schema"])},\n'
        f' "generator": {json.dumps(doc["generator"])},\n'
        ' "points": [\n' + body + "\n ]\n}\n"
    )
    assert json.loads(text) == doc
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(f"{len(points)} points -> {OUT}")
    print(f"max rel. discrepancy closed form vs definition: {mp.nstr(worst_cf, 5)}")
    print(f"max rel. discrepancy mp.diff vs exact partials / r: {mp.nstr(worst_diff, 5)}")
    print(f"max rel. discrepancy of the time-derivative identity: {mp.nstr(worst_id, 5)}")


if __name__ == "__main__":
    main()
