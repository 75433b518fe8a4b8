"""The classes of `blf export --lang python` against the Rust laws.

`run.sh` exports each module of `plants.rs`, installs it with pip, writes the
Rust laws' values with `python-vectors` and runs this file. Every value must
have the Rust law's bits, every error its message.
"""

import ast
import importlib
import inspect
import json
import os
from pathlib import Path

import numpy as np
import pytest

MODULES = ["ex1", "chain3", "funnel", "load", "single"]
VECTORS = Path(os.environ.get("BLF_VECTORS", "target/python/vectors"))
OUTPUTS = ["u", "z", "alpha", "v", "v_dot", "theta_hat_dot"]


def load(name):
    lines = (VECTORS / f"{name}.jsonl").read_text().splitlines()
    return json.loads(lines[0]), [json.loads(line) for line in lines[1:]]


def law_of(module, setup, law):
    kwargs = {k: setup[k] for k in ("params", "gamma") if k in setup}
    bounds = [setup[k] for k in ("ka", "kb") if k in setup]
    return getattr(module, law)(setup["gains"], *bounds, **kwargs)


def args_of(case):
    """The inputs of `u` and `control` in their order."""
    return [case[k] for k in ("x", "theta_hat", "yd", "ka_t", "kb_t") if k in case]


def classes_of(module):
    return sorted(c for c in dir(module) if isinstance(getattr(module, c), type))


def dtype_of(module):
    return np.float32 if module.__name__ == "single" else np.float64


def same_bits(got, want, dtype):
    """`got` holds exactly the values `want` (f64 or f32-in-f64) stands for."""
    got = np.asarray(got)
    want = np.asarray(want, dtype=np.float64).astype(dtype)
    assert got.dtype == dtype
    assert got.shape == want.shape
    uint = np.uint64 if dtype == np.float64 else np.uint32
    assert np.array_equal(got.view(uint), want.view(uint)), (got, want)


@pytest.fixture(params=MODULES)
def exported(request):
    module = importlib.import_module(request.param)
    setup, cases = load(request.param)
    return module, setup, cases


def test_every_point_as_the_rust_law(exported):
    module, setup, cases = exported
    dtype = dtype_of(module)
    laws = {}
    for case in cases:
        law = laws.setdefault(case["law"], law_of(module, setup, case["law"]))
        args = args_of(case)
        if "u" in case:
            u = law.u(*args)
            assert isinstance(u, float)
            same_bits(np.asarray(u, dtype=dtype), case["u"], dtype)
        else:
            with pytest.raises(ValueError) as e:
                law.u(*args)
            assert str(e.value) == case["u_error"]
        if "control" in case:
            out = law.control(*args)
            assert sorted(out) == sorted(case["control"])
            for name, want in case["control"].items():
                got = out[name]
                if np.ndim(want) == 0:
                    assert isinstance(got, float)
                    got = np.asarray(got, dtype=dtype)
                same_bits(got, want, dtype)
        else:
            with pytest.raises(ValueError) as e:
                law.control(*args)
            assert str(e.value) == case["control_error"]
    assert sorted(laws) == classes_of(module)


def test_a_batch_is_its_rows(exported):
    module, setup, cases = exported
    dtype = dtype_of(module)
    for name in {c["law"] for c in cases}:
        law = law_of(module, setup, name)
        ok = [c for c in cases if c["law"] == name and "control" in c]
        assert len(ok) > 50
        columns = [np.array(col) for col in zip(*map(args_of, ok))]
        same_bits(law.u(*columns), [c["u"] for c in ok], dtype)
        out = law.control(*columns)
        for key in out:
            same_bits(out[key], [c["control"][key] for c in ok], dtype)
        # Row-major or not, strided or not: the same values.
        flipped = [np.asfortranarray(col) for col in columns]
        same_bits(law.u(*flipped), [c["u"] for c in ok], dtype)
        same_bits(law.u(*[col[::2] for col in columns]), [c["u"] for c in ok[::2]], dtype)
        # One row as a batch of one is an array of one.
        one = law.u(*[col[:1] for col in columns])
        assert one.shape == (1,)
        # An empty batch is empty.
        assert law.u(*[col[:0] for col in columns]).shape == (0,)
        assert law.control(*[col[:0] for col in columns])["z"].shape == (0, module.ORDER)


def test_a_batch_names_its_first_bad_row(exported):
    module, setup, cases = exported
    for name in {c["law"] for c in cases}:
        law = law_of(module, setup, name)
        rows = [c for c in cases if c["law"] == name][:60]
        first = next(k for k, c in enumerate(rows) if "u_error" in c)
        columns = [np.array(col) for col in zip(*map(args_of, rows))]
        with pytest.raises(ValueError) as e:
            law.u(*columns)
        assert str(e.value) == f"row {first}: {rows[first]['u_error']}"
        first = next(k for k, c in enumerate(rows) if "control_error" in c)
        with pytest.raises(ValueError) as e:
            law.control(*columns)
        assert str(e.value) == f"row {first}: {rows[first]['control_error']}"


def test_one_row_broadcasts_against_a_batch(exported):
    module, setup, cases = exported
    dtype = dtype_of(module)
    name = cases[0]["law"]
    law = law_of(module, setup, name)
    ok = [c for c in cases if c["law"] == name and "control" in c]
    args = args_of(ok[0])
    batch = [np.array([a] * 3) for a in args]
    # Each input alone as a batch, the others as one row.
    for k in range(len(args)):
        mixed = [batch[j] if j == k else args[j] for j in range(len(args))]
        same_bits(law.u(*mixed), [ok[0]["u"]] * 3, dtype)
    # Lists and tuples are arrays too.
    same_bits(np.asarray(law.u(*[tuple(a) for a in args]), dtype), ok[0]["u"], dtype)


def test_shapes_and_lengths_are_checked(exported):
    module, setup, cases = exported
    law = law_of(module, setup, cases[0]["law"])
    args = [np.array(a) for a in args_of(cases[0])]
    n = module.ORDER
    names = list(inspect.signature(law.u).parameters)
    with pytest.raises(ValueError, match=rf"x must have shape \({n},\) or \(m, {n}\); got \[{n + 1}\]"):
        law.u(np.zeros(n + 1), *args[1:])
    with pytest.raises(ValueError, match=r"must have shape"):
        law.u(np.zeros((2, 2, n)), *args[1:])
    with pytest.raises(ValueError, match=rf"x has 3 rows but {names[1]} has 2"):
        law.control(np.zeros((3, n)), np.zeros((2, len(args[1]))), *args[2:])
    with pytest.raises(ValueError, match="gains has 1 values"):
        law_of(module, {**setup, "gains": [1.0]}, cases[0]["law"])
    with pytest.raises(ValueError, match="kappa1 must be finite and > 0"):
        law_of(module, {**setup, "gains": [-1.0] + setup["gains"][1:]}, cases[0]["law"])
    with pytest.raises(ValueError, match="parameter g_floor must be > 0, got -1"):
        getattr(module, cases[0]["law"])(
            setup["gains"], *[setup[k] for k in ("ka", "kb")],
            **{k: setup[k] for k in ("params", "gamma") if k in setup}, g_floor=-1.0,
        )


def test_bounds_params_and_gamma_are_checked():
    import chain3
    import ex1
    import load

    with pytest.raises(ValueError, match="parameter ka must be > 0, got 0"):
        ex1.Unified([1.0, 1.0], 0.0, 1.0)
    with pytest.raises(ValueError, match=r"ka and kb take one value per barrier step \(3\); got 2 and 3"):
        chain3.Unified([1.0] * 3, [1.0, 1.0], [1.0] * 3)
    with pytest.raises(ValueError, match="barrier step 2: parameter kb must be finite, got NaN"):
        chain3.Sblf([1.0] * 3, [1.0] * 3, [1.0, float("nan"), 1.0])
    with pytest.raises(ValueError, match="kappa_tilde takes one value per barrier step"):
        chain3.Unified([1.0] * 3, [1.0] * 3, [1.0] * 3, kappa_tilde=[1.0])
    with pytest.raises(ValueError, match="parameter kappa_tilde must be > 0, got 0"):
        ex1.Unified([1.0, 1.0], 0.5, 0.6, kappa_tilde=0.0)
    good = {"params": {"b": 1.5, "d": 0.3}, "gamma": [0.5]}
    with pytest.raises(ValueError, match=r"params has no \"d\": give every field of Params \(b, d\)"):
        load.Unified([1.0, 1.0], 0.5, 0.6, params={"b": 1.0}, gamma=[0.5])
    with pytest.raises(ValueError, match=r"params has \"mass\", which is not a field of Params"):
        load.Unified([1.0, 1.0], 0.5, 0.6, params={"b": 1.0, "d": 0.0, "mass": 2.0}, gamma=[0.5])
    with pytest.raises(ValueError, match="gamma has 2 values; the law adapts 1"):
        load.Unified([1.0, 1.0], 0.5, 0.6, params=good["params"], gamma=[0.5, 0.5])
    with pytest.raises(ValueError, match="parameter gamma must be > 0, got 0"):
        load.Sblf([1.0, 1.0], 0.5, 0.6, params=good["params"], gamma=[0.0])
    with pytest.raises(TypeError):
        load.Unified([1.0, 1.0], 0.5, 0.6, gamma=[0.5])
    # A non-finite parameter is the law's error at the call, as in Rust.
    law = load.Unified([1.0, 1.0], 0.5, 0.6, **good)
    law.set_params({"b": float("nan"), "d": 0.0})
    with pytest.raises(ValueError, match="plant parameter b is not finite"):
        law.u([0.1, 0.0], [0.0], [0.0, 0.0, 0.0])


def test_kappa_tilde_and_g_floor_change_the_law():
    import chain3
    import ex1

    x, yd = [0.1, 0.2], [0.0, 0.0, 0.0]
    paper = ex1.Unified([2.0, 1.0], 0.5, 0.6).u(x, yd)
    tight = ex1.Unified([2.0, 1.0], 0.5, 0.6, kappa_tilde=(0.5 + 0.6) / 4).u(x, yd)
    assert paper != tight
    chain3.Unified([1.0] * 3, [1.0] * 3, [1.0] * 3, kappa_tilde=[0.5, 0.6, 0.7]).u([0.1, 0, 0], [0] * 4)
    # ex1's g2 = 1 + x1² ≥ 1: a floor of 2 refuses every state.
    with pytest.raises(ValueError, match="input gain g2"):
        ex1.Unified([2.0, 1.0], 0.5, 0.6, g_floor=2.0).u(x, yd)


def test_the_stubs_describe_the_module(exported):
    module = exported[0]
    stub = Path(module.__file__).with_name("__init__.pyi")
    assert Path(module.__file__).with_name("py.typed").exists()
    tree = ast.parse(stub.read_text())
    classes = {c.name: c for c in tree.body if isinstance(c, ast.ClassDef)}
    assert sorted(classes) == classes_of(module)
    for name, node in classes.items():
        cls = getattr(module, name)
        methods = {f.name: f for f in node.body if isinstance(f, ast.FunctionDef)}
        assert sorted(methods) == sorted(
            m for m in ("__init__", "u", "control", "set_params") if hasattr(cls, m)
        )
        for method, f in methods.items():
            stubbed = [a.arg for a in f.args.args + f.args.kwonlyargs][1:]
            real = inspect.signature(cls if method == "__init__" else getattr(cls, method))
            assert stubbed == [p for p in real.parameters if p != "self"], (name, method)
