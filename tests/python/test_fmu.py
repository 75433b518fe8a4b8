"""The FMUs of `blf export --lang fmu`, loaded by FMPy, against the Rust laws.

`run.sh` builds `blf` (BLF_BIN), writes the Rust laws' values with
`python-vectors` (BLF_VECTORS) and installs the Python export (the same laws,
bit for bit, as test_export.py checks).
"""

import csv
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

VECTORS = Path(os.environ.get("BLF_VECTORS", "target/python/vectors"))
BLF = os.environ.get("BLF_BIN", "target/debug/blf")
PLANTS = Path(__file__).with_name("plants.rs")
MODULES = ["ex1", "chain3", "funnel", "load", "single"]


def export(tmp: Path, module: str, law: str) -> Path:
    out = tmp / f"{module}-{law}"
    subprocess.run(
        [BLF, "export", "--lang", "fmu", "--module", module, "--law", law, "--out", str(out), str(PLANTS)],
        check=True,
        capture_output=True,
    )
    return out / f"{module}.fmu"


class Slave:
    """One instance of an FMU, by variable name."""

    def __init__(self, path: Path):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="law",
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def set(self, values: dict):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def status(self):
        return self.fmu.getInteger([self.vr["status"]])[0]

    def restart(self, values: dict):
        """Back to the start values, then `values`, then initialized (θ̂ from its start)."""
        self.fmu.reset()
        self.fmu.setupExperiment(startTime=0.0)
        self.set(values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def parameters(setup: dict, moving: bool = False) -> dict:
    """The FMU's parameters from a vectors file's constructor arguments
    (with moving bounds, `ka`, `kb` are z2's: `ka2`, `kb2`)."""
    p = {f"kappa{i + 1}": k for i, k in enumerate(setup["gains"])}
    if moving:
        p["ka2"], p["kb2"] = setup["ka"], setup["kb"]
        setup = {k: v for k, v in setup.items() if k not in ("ka", "kb")}
    if isinstance(setup.get("ka"), list):
        for j, (ka, kb) in enumerate(zip(setup["ka"], setup["kb"])):
            s = "" if j == 0 else str(j + 1)
            p[f"ka{s}"], p[f"kb{s}"] = ka, kb
    elif "ka" in setup:
        p["ka"], p["kb"] = setup["ka"], setup["kb"]
    p.update(setup.get("params", {}))
    for q, g in enumerate(setup.get("gamma", [])):
        p[f"gamma{q + 1}"] = g
    return p


def inputs(case: dict, n: int) -> dict:
    values = {f"x{i + 1}": v for i, v in enumerate(case["x"])}
    values["yd"] = case["yd"][0]
    values.update({f"yd_d{m}": case["yd"][m] for m in range(1, n + 1)})
    for bound in ("ka", "kb"):
        if f"{bound}_t" in case:
            values[bound] = case[f"{bound}_t"][0]
            values.update({f"{bound}_d{m}": case[f"{bound}_t"][m] for m in range(1, n + 1)})
    return values


def load(module):
    lines = (VECTORS / f"{module}.jsonl").read_text().splitlines()
    return json.loads(lines[0]), [json.loads(line) for line in lines[1:]]


def bits(values, dtype):
    return np.asarray(values, dtype=np.float64).astype(dtype).view(np.uint64 if dtype == np.float64 else np.uint32)


@pytest.mark.parametrize("module", MODULES)
def test_every_law_as_the_rust_law(tmp_path, module):
    setup, cases = load(module)
    laws = sorted({c["law"] for c in cases})
    dtype = np.float32 if module == "single" else np.float64
    for law in laws:
        path = export(tmp_path, module, law.lower())
        assert validate_fmu(str(path)) == []
        slave = Slave(path)
        n = len(cases[0]["x"])
        outputs = ["u"] + [f"z{i}" for i in range(1, n + 1)] + ["v", "v_dot"]
        adaptive = "theta_hat" in cases[0]
        if adaptive:
            outputs += ["theta_hat_dot1"]
        moving = "ka_t" in cases[0]
        slave.set(parameters(setup, moving))
        checked = 0
        for case in (c for c in cases if c["law"] == law):
            if adaptive:
                slave.restart({**parameters(setup), "theta_hat1_start": case["theta_hat"][0]})
            slave.set(inputs(case, n))
            got = slave.get(outputs)
            if "control" in case:
                assert slave.status() == 0
                c = case["control"]
                want = [c["u"], *c["z"], c["v"], c["v_dot"], *c.get("theta_hat_dot", [])]
                # The FMU's Reals are doubles: an f32 law's values exactly.
                assert np.array_equal(np.asarray(got, dtype=np.float64).astype(dtype).astype(np.float64), got)
                assert np.array_equal(bits(got, dtype), bits(want, dtype)), (law, case, got, want)
                checked += 1
            else:
                assert slave.status() != 0, (law, case)
        assert checked > 50
        slave.close()


def test_a_simulation_with_input_signals_gives_the_rust_law(tmp_path):
    """FMPy drives the inputs of ex1's unified law; at each recorded point
    u is the law's at the inputs recorded with it."""
    import ex1

    path = export(tmp_path, "ex1", "unified")
    t = np.linspace(0.0, 2.0, 201)
    signals = np.array(
        list(zip(t, 0.3 * np.sin(3 * t), 0.2 * np.cos(t), 0.1 * np.sin(t), 0.1 * np.cos(t), -0.1 * np.sin(t))),
        dtype=[("time", np.float64), ("x1", np.float64), ("x2", np.float64), ("yd", np.float64),
               ("yd_d1", np.float64), ("yd_d2", np.float64)],
    )
    names = ["u", "z1", "z2", "x1", "x2", "yd", "yd_d1", "yd_d2"]
    result = simulate_fmu(
        str(path), stop_time=2.0, step_size=1e-3, output_interval=1e-3, input=signals,
        start_values={"kappa1": 2.0, "kappa2": 1.0, "ka": 0.5, "kb": 0.6}, output=names + ["status"],
    )
    assert len(result) == 2001
    assert (result["status"] == 0).all()
    law = ex1.Unified([2.0, 1.0], 0.5, 0.6)
    x = np.column_stack([result["x1"], result["x2"]])
    yd = np.column_stack([result["yd"], result["yd_d1"], result["yd_d2"]])
    # The inputs moved, and u with them.
    assert np.ptp(result["x1"]) > 0.5 and np.ptp(result["u"]) > 0.1
    assert np.array_equal(result["u"].view(np.uint64), law.u(x, yd).view(np.uint64))
    assert np.array_equal(result["z2"], law.control(x, yd)["z"][:, 1])


def rk4(f, x, u, h, steps):
    dt = h / steps
    for _ in range(steps):
        k1 = f(x, u)
        k2 = f([a + dt / 2 * b for a, b in zip(x, k1)], u)
        k3 = f([a + dt / 2 * b for a, b in zip(x, k2)], u)
        k4 = f([a + dt * b for a, b in zip(x, k3)], u)
        x = [a + dt / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]
    return x


def test_a_closed_loop_with_the_plant_reproduces_the_rust_rig(tmp_path):
    """A master of our own: the adaptive FMU of `load` samples the plant every
    1 ms and its u is held in between, as on the Rust rig (sim::Rig::zoh);
    θ̂ is the FMU's state. The states and estimate match the Rust run's."""
    path = export(tmp_path, "load", "unified")
    slave = Slave(path)
    b, d = 1.5, 0.3
    slave.restart({"kappa1": 2.0, "kappa2": 1.0, "ka": 0.5, "kb": 0.6, "b": b, "d": d, "gamma1": 0.5,
                   "theta_hat1_start": 0.0})

    def plant(x, u):
        x1, x2 = x
        return [0.1 * x1 * x1 + x2, 0.1 * x1 * x2 - 0.2 * x1 + d + (b + x1 * x1) * u]

    with open(VECTORS / "load_zoh.csv") as f:
        rust = [[float(v) for v in row] for row in list(csv.reader(f))[1:]]
    h = 1e-3
    x = [0.1, 0.0]
    worst_x = worst_theta = 0.0
    for k, (t, x1, x2, theta) in enumerate(rust):
        assert math.isclose(t, k * h, abs_tol=1e-12)
        worst_x = max(worst_x, abs(x[0] - x1), abs(x[1] - x2))
        slave.set({"x1": x[0], "x2": x[1], "yd": 0.2 * math.sin(t), "yd_d1": 0.2 * math.cos(t),
                   "yd_d2": -0.2 * math.sin(t)})
        u, estimate = slave.get(["u", "theta_hat1"])
        assert slave.status() == 0
        worst_theta = max(worst_theta, abs(estimate - theta))
        x = rk4(plant, x, u, h, 4)
        slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    slave.close()
    # 1.3e-15 and 1.7e-15 when measured (pytest -s shows the line).
    print(f"worst |x - x_rust| = {worst_x:.2e}, worst |theta_hat - theta_hat_rust| = {worst_theta:.2e}")
    assert rust[-1][3] > 0.2  # the estimate moved toward d
    assert worst_x < 1e-12 and worst_theta < 1e-12
