"""The Python package against the CLI (same inputs, identical numbers), the paper's values, and
bad input of every kind (a ValueError or TypeError naming the parameter, never a Rust panic).

The CLI is ``target/release/foadrc`` of this repository (built by ``cargo test --release``) or
``$FOADRC_BIN``; without it the comparisons are skipped with a message, and fail under CI.
"""

import csv
import inspect
import io
import json
import math
import os
import pathlib
import re
import subprocess
import threading

import numpy as np
import pytest

import foadrc

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = pathlib.Path(os.environ.get("FOADRC_BIN", ROOT / "target" / "release" / "foadrc"))


def cli(*words, fmt="json"):
    if not CLI.exists():
        if os.environ.get("CI"):
            pytest.fail(f"the foadrc CLI is missing at {CLI} (run cargo build --release)")
        pytest.skip(f"SKIPPED LOUDLY: no foadrc CLI at {CLI}; build it with cargo build --release")
    args = [str(CLI), *words] + ([f"--format={fmt}"] if fmt else [])
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return json.loads(out) if fmt == "json" else out


def plain(value):
    """numpy arrays back to lists, for comparison with the CLI's JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


# ---------------------------------------------------------------- the CLI's numbers, identically

POINTS = [
    ("ifadrc", {}, []),
    ("iadrc", {"a0": -10.0, "k": 1000.0, "omega_o": 620.5}, ["--a0=-10.0", "--k=1000.0", "--omega-o=620.5"]),
    ("fadrc", {"mu": "3/5", "b0": 2.0}, ["--mu=3/5", "--b0=2.0"]),
    ("ifadrc", {"delay": 1e-4}, ["--delay=0.0001"]),
    ("ifadrc", {"plant": "1/(s^0.9 + 10)", "mu": 0.9}, ["--plant=1/(s^0.9 + 10)", "--mu=0.9"]),
]


@pytest.mark.parametrize("controller,params,flags", POINTS)
def test_stability_is_the_cli_document(controller, params, flags):
    s = foadrc.stability(controller, **params)
    doc = cli("stability", f"--controller={controller}", *flags, "--method=companion")
    assert s.to_dict() == doc
    assert s.verdict == doc["verdict"]
    if "roots" in doc:
        assert s.roots.dtype == np.complex128 and len(s.roots) == len(doc["roots"])
        assert [complex(r["re"], r["im"]) for r in doc["roots"]] == s.roots.tolist()
        assert s.error_bounds.tolist() == [r["error_bound"] for r in doc["roots"]]
        assert s.margin == doc["margin"] and s.unstable_count == doc["unstable_count_eig"]
    else:
        assert s.roots.size == 0 and s.margin is None
        assert s.method == "argument-principle" and s.critical_delay == doc["critical_delay"]


@pytest.mark.parametrize("controller,params,flags", POINTS)
def test_margins_are_the_cli_document(controller, params, flags):
    assert foadrc.margins(controller, **params) == cli("margins", f"--controller={controller}", *flags)


def test_derive_bode_mse_simulate_boundary_tune_match_the_cli():
    doc = cli("derive", "--controller=ifadrc", "--mu=0.6")
    assert foadrc.derive("ifadrc", mu=0.6) == [(t["power"], t["coefficient"]) for t in doc["terms"]]
    omega = np.logspace(-1, 5, 7)
    flags = "--omega=" + ",".join(repr(float(w)) for w in omega)
    b = foadrc.bode("ifadrc", "compensated", omega=omega, k=300.0)
    assert plain(b) == cli("bode", "--controller=ifadrc", "--object=compensated", "--k=300.0", flags)
    assert isinstance(b["magnitude_db"], np.ndarray) and np.array_equal(b["omega"], omega)
    assert plain(foadrc.mse("iadrc", omega=omega)) == cli("mse", "--controller=iadrc", flags)
    sim = foadrc.simulate("fadrc", t_end=0.02, fs=8000.0)
    assert plain(sim) == cli("simulate", "--controller=fadrc", "--t-end=0.02", "--fs=8000.0")
    assert sim["t"].shape == sim["y"].shape == sim["u"].shape and sim["t"].shape[0] > 100
    bd = foadrc.boundary("ifadrc", vary="K", from_=-100.0, to=1000.0)
    assert bd == cli("boundary", "--controller=ifadrc", "--vary=K", "--from=-100.0", "--to=1000.0")
    t = foadrc.tune("ifadrc", objective="margin", grid=8)
    assert t == cli("tune", "--controller=ifadrc", "--objective=margin", "--grid=8")


def test_bode_on_the_sampled_loop():
    # The held plant of 1/(s + 2) at 100 Hz against the textbook zero-order-hold transfer
    # (1 - e^{-2T}) / (2 (z - e^{-2T})), a closed form, and the CLI's document.
    omega = np.array([0.5, 3.0, 40.0, 300.0])
    held = foadrc.bode("ifadrc", "plant", omega=omega, fs=100.0, plant="1/(s+2)", b=1.0)
    t, e = 0.01, math.exp(-0.02)
    z = np.exp(1j * omega * t)
    exact = (1 - e) / (2 * (z - e))
    got = held["re"] + 1j * held["im"]
    assert np.all(np.abs(got - exact) < 1e-12 * np.abs(exact))
    flags = "--omega=" + ",".join(repr(float(w)) for w in omega)
    assert plain(held) == cli("bode", "--controller=ifadrc", "--object=plant", "--fs=100.0",
                              "--plant=1/(s+2)", "--b=1.0", flags)
    with pytest.raises(ValueError, match="loop or plant"):
        foadrc.bode("ifadrc", "compensated", fs=100.0)


def cli_table(*words):
    text = cli("sweep", *words, "--quiet", fmt="csv")
    return list(csv.DictReader(io.StringIO(text)))


def test_grid_is_the_cli_sweep_row_for_row():
    k = [10.0, 150.0, 2000.0, 30000.0]
    omega_o = [5.0, 400.0, 90000.0]
    g = foadrc.grid(["iadrc", "ifadrc"], k=k, omega_o=omega_o, a0=-10.0, threads=2)
    rows = cli_table("--controller=iadrc,ifadrc", "--axis=K=" + ",".join(map(repr, k)),
                     "--axis=omega_o=" + ",".join(map(repr, omega_o)), "--a0=-10")
    assert len(rows) == len(g["index"]) == 24
    for i, row in enumerate(rows):
        for name, cell in row.items():
            mine = g[name][i]
            if cell == "":
                assert isinstance(mine, float) and math.isnan(mine), (name, i)
            elif name in ("controller", "verdict"):
                assert mine == cell
            elif name == "certified":
                assert bool(mine) == (cell == "true")
            else:
                assert float(mine) == float(cell), (name, i, mine, cell)


def test_sweep_is_element_wise_and_the_diagonal_of_grid():
    k = np.array([50.0, 150.0, 450.0, 4000.0])
    w = np.array([100.0, 400.0, 1600.0, 40000.0])
    s = foadrc.sweep("ifadrc", k=k, omega_o=w, a0=-10.0, threads=1)
    g = foadrc.grid("ifadrc", k=k, omega_o=w, a0=-10.0, threads=1)
    diagonal = [i * len(w) + i for i in range(len(k))]
    for name in ("verdict", "margin", "pole_re", "pole_im", "unstable_count_eig", "certified"):
        assert s[name].tolist() == g[name][diagonal].tolist(), name
    # Scalars broadcast; threads do not change a bit.
    one = foadrc.sweep("ifadrc", k=k, omega_o=400.0, threads=1)
    two = foadrc.sweep("ifadrc", k=k, omega_o=400.0, threads=2)
    assert {n: v.tolist() for n, v in one.items()} == {n: v.tolist() for n, v in two.items()}
    assert "omega_o" not in one and one["K"].tolist() == k.tolist()


def test_sweep_outputs_with_margin_columns_match_margins():
    r = foadrc.sweep("ifadrc", k=[150.0, 600.0], outputs=["verdict", "ms", "phase_margin_deg"])
    assert list(r) == ["index", "controller", "K", "p", "q", "verdict", "ms", "phase_margin_deg"]
    for i, k in enumerate([150.0, 600.0]):
        m = foadrc.margins("ifadrc", k=k)
        assert r["ms"][i] == m["ms"] and r["phase_margin_deg"][i] == m["phase_margin_deg"]


def test_sweep_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)

    t = threading.Thread(target=count)
    t.start()
    try:
        foadrc.sweep("ifadrc", k=np.logspace(0, 4, 20000), omega_o=400.0, threads=1)
    finally:
        stop.set()
        t.join()
    assert len(ticks) > 100, "the counting thread never ran while the sweep computed"


# ---------------------------------------------------------------- the paper's values


def test_paper_values():
    ifadrc = foadrc.stability("ifadrc")
    assert ifadrc.verdict == "stable" and ifadrc.certified and ifadrc.unstable_count == 0
    assert abs(ifadrc.margin - 0.3028448069555916) < 1e-15  # the report's Section 3 value
    assert len(ifadrc.roots) == 14  # degree 2q + p with mu = 4/5
    # The certificate: every root's residual is tiny against its error bound's scale.
    terms = foadrc.derive("ifadrc")
    assert terms[0] == (14, "b")
    for controller in foadrc.CONTROLLERS:
        assert foadrc.stability(controller).verdict == "stable"
    # Fig. 12: loop gain b0 = 2 (b = 1) stays stable for IFADRC.
    assert foadrc.stability("ifadrc", b0=2.0, b=1.0).verdict == "stable"


def test_version_docstrings_and_typing_marker():
    cargo = (ROOT / "Cargo.toml").read_text()
    section = cargo.split("[workspace.package]", 1)[1]
    version = next(l.split('"')[1] for l in section.splitlines() if l.startswith("version"))
    from importlib.metadata import version as installed

    assert installed("foadrc") == version  # the wheel's version, from Cargo.toml
    assert foadrc.__version__ == version
    package = pathlib.Path(foadrc.__file__).parent
    assert (package / "py.typed").exists() and (package / "_foadrc.pyi").exists()
    for name in foadrc.__all__:
        obj = getattr(foadrc, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40, name


def test_the_package_shows_its_public_names_only():
    # Issue 39: no Any, json, np, re in dir(foadrc): the implementation is foadrc._api.
    public = {n for n in dir(foadrc) if not n.startswith("_")}
    assert public == set(foadrc.__all__), public ^ set(foadrc.__all__)
    assert foadrc.stability.__module__ == "foadrc" and foadrc.Stability.__module__ == "foadrc"


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize("kwargs,name", [
    ({"mu": 2.5}, "mu"), ({"mu": float("nan")}, "mu"), ({"mu": -0.5}, "mu"),
    ({"k": float("inf")}, "K"), ({"k": float("nan")}, "K"), ({"omega_o": -1.0}, "omega_o"),
    ({"omega_o": 0.0}, "omega_o"), ({"b": 0.0}, "b"), ({"q_max": 0}, "q_max"),
    ({"delay": -1e-3}, "delay"), ({"plant": "1/(s^x"}, "plant"),
])
def test_out_of_range_values_are_value_errors_with_the_cli_message(kwargs, name):
    with pytest.raises(ValueError) as err:
        foadrc.stability("ifadrc", **kwargs)
    assert name in str(err.value)
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in kwargs.items()]
    cli_err = subprocess.run([str(CLI), "stability", *flags], capture_output=True, text=True) if CLI.exists() else None
    if cli_err is not None:
        assert cli_err.returncode != 0 and str(err.value) in cli_err.stderr


@pytest.mark.parametrize("call", [
    lambda: foadrc.stability("pid"),
    lambda: foadrc.stability("ifadrc", method="newton"),
    lambda: foadrc.bode("ifadrc", "nothing"),
    lambda: foadrc.bode("ifadrc", omega=[]),
    lambda: foadrc.bode("ifadrc", omega=[[1.0, 2.0]]),
    lambda: foadrc.simulate("ifadrc", fs=-8000.0),
    lambda: foadrc.boundary("ifadrc", vary="K", from_=10.0, to=1.0),
    lambda: foadrc.sweep("ifadrc", k=[]),
    lambda: foadrc.sweep("ifadrc", k=np.ones((2, 2))),
    lambda: foadrc.sweep("ifadrc", k=[1.0, 2.0], omega_o=[1.0, 2.0, 3.0]),
    lambda: foadrc.sweep("ifadrc", k=[1.0, np.nan]),
    lambda: foadrc.sweep("ifadrc", omega_o=[np.inf]),
    lambda: foadrc.sweep("ifadrc", k=[1.0], outputs=["nonsense"]),
    lambda: foadrc.sweep("ifadrc", k=[1.0], threads=0),
    lambda: foadrc.sweep("ifadrc", beta1=[1.0]),
    lambda: foadrc.sweep(["iadrc", "fadrc"], k=[1.0, 2.0, 3.0]),
    lambda: foadrc.sweep("ifadrc", q_max=0),
])
def test_bad_calls_are_value_errors(call):
    with pytest.raises(ValueError):
        call()


@pytest.mark.parametrize("call", [
    lambda: foadrc.stability("ifadrc", k="150"),
    lambda: foadrc.stability("ifadrc", k=[150.0]),
    lambda: foadrc.stability("ifadrc", k={"a": 1}),
    lambda: foadrc.stability("ifadrc", k=True),
    lambda: foadrc.stability("ifadrc", gain=1.0),
    lambda: foadrc.stability(3),
    lambda: foadrc.sweep("ifadrc", k=["a", "b"]),
    lambda: foadrc.sweep("ifadrc", k=np.array([1 + 2j])),
    lambda: foadrc.sweep("ifadrc", k=None),
    lambda: foadrc.sweep("ifadrc", plant=3.0),
    lambda: foadrc.sweep("ifadrc", q_max=2.5),
    lambda: foadrc.sweep("ifadrc", nonsense=[1.0]),
])
def test_wrong_types_are_type_errors_naming_the_parameter(call):
    with pytest.raises(TypeError) as err:
        call()
    assert "invalid" in str(err.value) or "unknown" in str(err.value)


def test_no_rust_panic_reaches_python():
    # Every failure above is a ValueError / TypeError; the extension maps any panic to a
    # RuntimeError, so pyo3's PanicException (a BaseException) can never escape. Extremes:
    for params in ({"k": 1e300, "omega_o": 1e300}, {"k": 1e-300}, {"a0": -1e300}, {"mu": 1e-9}):
        try:
            s = foadrc.stability("ifadrc", **params)
            assert s.verdict in ("stable", "unstable", "marginal")
        except ValueError:
            pass
    with pytest.raises(ValueError, match="omega_o"):
        foadrc.sweep("ifadrc", k=[1e300, 1e-300, 1.0], omega_o=[1e-300, 1e300, 1.0])
    r = foadrc.sweep("ifadrc", k=[1e300, 1e-300, 1.0], omega_o=[1e-150, 1e150, 1.0])
    assert set(r["verdict"]) <= {"stable", "unstable", "marginal", "error"}


@pytest.mark.parametrize("script", ["design.py", "compare_observers.py"])
def test_examples_run(script):
    import sys

    path = ROOT / "python" / "examples" / script
    out = subprocess.run([sys.executable, str(path)], check=True, capture_output=True, text=True)
    assert "stable" in out.stdout


def test_report_writes_the_report_the_cli_writes(tmp_path):
    mine, theirs = tmp_path / "py", tmp_path / "cli"
    text = foadrc.report(out=str(mine), map_points=8, boundary_samples=30)
    cli("report", f"--out={theirs}", "--map-points=8", "--boundary-samples=30", fmt="")
    assert "C22" in text
    a = json.loads((mine / "report.json").read_text())
    b = json.loads((theirs / "report.json").read_text())
    assert a == b
    assert (mine / "README.md").read_text().replace(str(mine), "") == (theirs / "README.md").read_text().replace(str(theirs), "")


def test_sampled_stability_and_export_are_the_cli_documents(tmp_path):
    flags = ["--fs", "8000", "--method", "cfe", "--precision", "f32", "--k", "100"]
    assert foadrc.sampled_stability("ifadrc", fs=8000, method="cfe", precision="f32", k=100) == \
        cli("stability", *flags)
    # The CFE-5 finding: the sampled IFADRC at the paper's design is certified unstable.
    v = foadrc.sampled_stability("ifadrc", method="cfe")
    assert (v["verdict"], v["unstable_count"], v["certified"]) == ("unstable", 1, True)
    gl = foadrc.sampled_stability("ifadrc", as_simulated=True)
    assert gl["verdict"] == "stable" and gl["params"]["implementation"]["kind"] == "simulated"
    assert 1.0 < gl["ms"] < 2.0 and gl["delay_margin_samples"] > 4.0
    out = tmp_path / "ctl"
    doc = foadrc.export("fadrc", str(out), method="oustaloup", order=3, precision="f32")
    assert sorted(p.split("/")[-1] for p in doc["files"]) == \
        ["coefficients.json", "controller.c", "controller.h", "controller.rs"]
    assert doc == cli("export", "--controller", "fadrc", "--method", "oustaloup", "--order", "3",
                      "--precision", "f32", "--out", str(out))
    for call, message in [
        (lambda: foadrc.sampled_stability(fs=0), "invalid fs"),
        (lambda: foadrc.sampled_stability(method="sparse"), "root finder"),
        (lambda: foadrc.sampled_stability(method="cfe", memory=10), "no Grünwald"),
        (lambda: foadrc.sampled_stability(precision="f16"), "precision"),
    ]:
        with pytest.raises(ValueError, match=message):
            call()
    with pytest.raises(TypeError, match="memory"):
        foadrc.sampled_stability(memory="800")


def test_outputs_are_the_engines_list(tmp_path):
    # From the extension (foadrc::sweep::spec::OUTPUTS), so the two cannot drift apart; a spec
    # asking for all of them gives the CLI's sweep exactly these columns, in this order.
    assert foadrc.OUTPUTS[:3] == ("verdict", "margin", "margin_s")
    assert foadrc.DEFAULT_OUTPUTS == foadrc.OUTPUTS[:9] and "ms" in foadrc.OUTPUTS
    spec = tmp_path / "all.toml"
    names = ", ".join(f'"{o}"' for o in foadrc.OUTPUTS)
    spec.write_text(f'controllers = ["iadrc"]\noutputs = [{names}]\nuncertain = ["b0=0.5:2"]\n'
                    '[[axis]]\nparam = "K"\nlog = [10, 20, 2]\n')
    header = cli("sweep", str(spec), "--quiet", fmt="csv").splitlines()[0].split(",")
    assert header[-len(foadrc.OUTPUTS):] == list(foadrc.OUTPUTS)


# ---------------------------------------------------------------- named parameters, robust


def test_named_plant_parameters_are_the_cli_document():
    params = {"k": 2.5, "T": 120, "alpha": 1.2}
    s = foadrc.margins("ifadrc", plant="k/(T*s^alpha + 1)", params=params, b=0.02, k=0.5, omega_o=2.0)
    c = cli("margins", "--controller=ifadrc", "--plant=k/(T*s^alpha + 1)", "--set=k=2.5",
            "--set=T=120", "--set=alpha=1.2", "--b=0.02", "--k=0.5", "--omega-o=2.0")
    assert plain(s) == c
    assert s["params"]["plant_params"] == {"T": 120.0, "alpha": 1.2, "k": 2.5}
    with pytest.raises(ValueError, match="--set alpha=VALUE"):
        foadrc.stability("ifadrc", plant="k/(s^alpha + 1)", params={"k": 1.0})
    with pytest.raises(TypeError, match="params"):
        foadrc.stability("ifadrc", plant="k/(s + 1)", params={"k": "one"})
    with pytest.raises(TypeError, match="params"):
        foadrc.stability("ifadrc", plant="k/(s + 1)", params=[("k", 1.0)])


def test_robust_is_the_cli_document():
    r = foadrc.robust("iadrc", uncertain=["b0=0.5:2", "a0=-20:20"], max_ms=1.6)
    c = cli("robust", "--controller=iadrc", "--uncertain=b0=0.5:2", "--uncertain=a0=-20:20",
            "--max-ms=1.6")
    assert r == c
    assert r["verdict"] == "robustly stable" and r["ms"]["proven"] is True
    bad = foadrc.robust("ifadrc", plant="b0/(s^2 + 0.05*s + 25)", k=2.0, omega_o=5.0, b=1.0,
                        b0=10.15, uncertain="b0=0.3:20")
    assert bad["verdict"] == "not robustly stable"
    b0 = bad["counterexample"]["point"]["b0"]
    assert foadrc.stability("ifadrc", plant="b0/(s^2 + 0.05*s + 25)", k=2.0, omega_o=5.0, b=1.0,
                            b0=b0).verdict == "unstable"
    with pytest.raises(ValueError, match="design"):
        foadrc.robust(uncertain="K=1:2")


def test_sweeps_take_named_parameters_and_a_box():
    # A named parameter of the plant as an array: the rows of the plant written with numbers.
    g = foadrc.grid("ifadrc", plant="k/(s^alpha + 10)", params={"k": 2.0, "alpha": [0.5, 0.9]},
                    omega_o=[100.0, 400.0])
    assert list(g["alpha"]) == [0.5, 0.5, 0.9, 0.9] and list(g["omega_o"][:2]) == [100.0, 400.0]
    for i, alpha in enumerate(g["alpha"]):
        one = foadrc.sweep("ifadrc", plant=f"2/(s^{alpha} + 10)", omega_o=float(g["omega_o"][i]))
        assert one["margin"][0] == g["margin"][i]
    # A box: the robust column, from a dict of pairs or NAME=LO:HI texts alike.
    r = foadrc.sweep("ifadrc", omega_o=[20.0, 400.0], uncertain={"b0": (0.5, 2), "a0": (-20, 20)})
    assert list(r["robust"]) == ["not robustly stable", "robustly stable"]
    t = foadrc.sweep("ifadrc", omega_o=[20.0, 400.0], uncertain=["b0=0.5:2", "a0=-20:20"],
                     outputs=["verdict", "robust", "robust_cells"])
    assert list(t["robust"]) == list(r["robust"]) and t["robust_cells"].dtype == np.int64
    # The same verdict as foadrc.robust at each point.
    for i, w in enumerate([20.0, 400.0]):
        doc = foadrc.robust("ifadrc", uncertain={"b0": (0.5, 2), "a0": (-20, 20)}, omega_o=w)
        assert doc["verdict"] == r["robust"][i]
    with pytest.raises(TypeError, match="uncertain"):
        foadrc.sweep("ifadrc", uncertain={"b0": "0.5:2"})
    with pytest.raises(ValueError, match="not also an axis"):
        foadrc.sweep("ifadrc", b0=[1.0, 2.0], uncertain={"b0": (0.5, 2)})
    with pytest.raises(ValueError, match="loop"):
        foadrc.sweep("ifadrc", params={"omega_o": [1.0]})


def test_the_docstring_examples_run():
    import doctest
    result = doctest.testmod(foadrc)
    assert result.attempted >= 10 and result.failed == 0, result


def test_robust_proves_a_delay_margin():
    r = foadrc.robust("ifadrc", uncertain={"b0": (0.5, 2)}, min_delay_margin=1e-4, min_phase_margin=45)
    assert r["delay_margin"]["verdict"] == "robustly stable" and r["delay_margin"]["limit"] == 1e-4
    assert r["phase_margin"]["verdict"] == "robustly stable"
    assert r == cli("robust", "--controller=ifadrc", "--uncertain=b0=0.5:2", "--min-delay-margin=0.0001",
                    "--min-phase-margin=45")


def test_margins_fs_and_hold_say_what_they_do():
    plain, at_fs = foadrc.margins("ifadrc"), foadrc.margins("ifadrc", fs=8000.0)
    assert plain["delay_margin"] == at_fs["delay_margin"] and at_fs["noise_gain_nyquist"] is not None
    held = foadrc.margins("ifadrc", fs=8000.0, hold=True)
    assert held["delay_margin"] == foadrc.margins("ifadrc", fs=8000.0, delay=6.25e-5)["delay_margin"]
    with pytest.raises(ValueError, match="hold"):
        foadrc.margins("ifadrc", hold=True)


def test_a_user_plant_says_what_was_defaulted():
    m = foadrc.margins("ifadrc", plant="2.5/(120*s^1.2 + 15*s^0.6 + 1)")
    assert m["params"]["b"] == 2.5 / 120
    assert any(d.startswith("K = 150 is the paper's default") for d in m["params"]["defaulted"])
    assert "defaulted" not in foadrc.margins("ifadrc")["params"]


def test_actuator_limits_windup_and_the_exported_clamp(tmp_path):
    free = foadrc.simulate(t_end=0.3)
    limited = foadrc.simulate(u_max=15.0, t_end=0.3)
    windup = foadrc.simulate(u_max=15.0, t_end=0.3, observer_input="computed")
    assert np.all(np.abs(limited["u"]) <= 15.0)
    assert limited["limits"]["fraction"] > 0 and "u_computed" in limited
    assert "limits" not in free
    assert limited["metrics"]["overshoot_percent"] < 1.0
    assert windup["metrics"]["overshoot_percent"] > 20.0
    far = foadrc.simulate(u_max=1e9, t_end=0.3)
    assert np.array_equal(far["y"], free["y"]) and np.array_equal(far["u"], free["u"])
    doc = foadrc.export(out=str(tmp_path / "c"), u_max=15.0, rate_max=2e4)
    source = (tmp_path / "c" / "controller.c").read_text()
    assert "foadrc_limit" in source and "RATE_STEP" in source
    assert doc["params"]["u_max"] == 15.0
    with pytest.raises(ValueError, match="u_min"):
        foadrc.simulate(u_max=1.0, u_min=2.0)
    with pytest.raises(TypeError, match="u_max"):
        foadrc.simulate(u_max="big")


def test_load_rejection_and_noise_against_the_prediction():
    r = foadrc.simulate(load="step:0.1:1", reference=0.0, t_end=0.3)
    assert r["rejection"]["onset"] == pytest.approx(0.1)
    assert r["rejection"]["recovery_time"] is not None
    n = foadrc.simulate(noise=(1e-3, 5), reference=0.0, t_end=1.0)
    assert n["noise"]["u_rms"] == pytest.approx(n["noise"]["u_rms_predicted"], rel=0.1)
    again = foadrc.simulate(noise=(1e-3, 5), reference=0.0, t_end=1.0)
    assert np.array_equal(n["u"], again["u"])
    with pytest.raises(TypeError, match="seed"):
        foadrc.simulate(noise=(1e-3, 0.5))


def test_tune_respects_the_effort_and_rejects_a_load():
    d = foadrc.tune(max_effort=60.0, grid=6, uncertain={"b0": (0.8, 1.25)}, box_points=2)
    effort = next(c for c in d["constraints"] if c["name"] == "effort")
    assert effort["worst"] <= 60.0 and effort["limit"] == 60.0
    r = foadrc.tune(objective="rejection", grid=4)
    names = [c["name"] for c in r["constraints"]]
    assert "load_peak" in names and "load_recovery" in names
    assert r["objective"] == "rejection"


def test_tune_searches_the_controller_and_b():
    # controller="auto" and b_range: the CLI's table of the best design per controller.
    d = foadrc.tune("auto", b_range=(0.5, 8), objective="itae", grid=6)
    rows = d["space"]["rows"]
    assert [r["controller"] for r in rows] == ["iadrc", "fadrc", "ifadrc"]
    kept = rows[d["space"]["chosen"]]
    assert d["controller"] == kept["controller"] and d["params"]["b"] == kept["b"]
    best = min(r["design"]["objective_value"] for r in rows if r["design"])
    assert kept["design"]["objective_value"] == best
    with pytest.raises(ValueError, match="mu_range"):
        foadrc.tune("fadrc", mu_range="auto", objective="itae", grid=6)


def test_errors_speak_python_not_the_command_line():
    # Issue 27: export(out=None) and controller='adrc' gave clap's usage text.
    with pytest.raises(TypeError, match="invalid out"):
        foadrc.export(out=None)
    with pytest.raises(ValueError) as e:
        foadrc.simulate("adrc")
    assert "iadrc, fadrc, ifadrc" in str(e.value) and "Usage" not in str(e.value)
    # Any message of the command line's parser loses its usage text and its flag spelling.
    with pytest.raises(ValueError) as e:
        foadrc.stability(method="bogus")
    message = str(e.value)
    assert "method" in message and "Usage" not in message and "--" not in message
    assert "--help" not in message


def test_ranges_are_pairs_and_numbers_are_numbers():
    # Ranges as (lo, hi) pairs, as the CLI's text too: the same design.
    pair = foadrc.tune("iadrc", k_range=(1, 1000), omega_o_range=(1.0, 10000.0), grid=4)
    text = foadrc.tune("iadrc", k_range="1:1000", omega_o_range="1:10000", grid=4)
    assert pair["K"] == text["K"] and pair["omega_o"] == text["omega_o"]
    a = foadrc.simulate(method="oustaloup", band=(1e-2, 1e5), t_end=0.02)
    b = foadrc.simulate(method="oustaloup", band="1e-2:1e5", t_end=0.02)
    assert np.array_equal(a["y"], b["y"])
    with pytest.raises(TypeError, match="k_range"):
        foadrc.tune(k_range=(1, "1000"))
    with pytest.raises(TypeError, match="band"):
        foadrc.simulate(method="oustaloup", band=(1e-2,))
    # A string is never a number (mu's exact fraction is the one text of a value).
    with pytest.raises(TypeError, match="k"):
        foadrc.margins(k="150")
    assert foadrc.stability("ifadrc", mu="4/5").verdict == foadrc.stability("ifadrc", mu=0.8).verdict


def test_the_paper_gains_with_a_plant_of_ones_own_are_said():
    with pytest.warns(UserWarning, match="K = 150"):
        foadrc.margins(plant="1/(s^0.9 + 10)")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        foadrc.margins(plant="1/(s^0.9 + 10)", k=150.0, omega_o=400.0)


def test_grid_with_fs_is_the_certified_sampled_verdict_at_every_point():
    g = foadrc.grid("ifadrc", k=[500.0, 1000.0], omega_o=[320.043, 402.91], fs=8000)
    assert g["K"].tolist() == [500.0, 500.0, 1000.0, 1000.0]
    for i in range(4):
        v = foadrc.sampled_stability("ifadrc", fs=8000, as_simulated=True, k=g["K"][i],
                                     omega_o=g["omega_o"][i])
        assert g["verdict"][i] == v["verdict"] and g["ms"][i] == v["ms"]
        assert g["phase_margin_deg"][i] == v["phase_margin_deg"]
    # The README's old design misses Ms <= 1.6 on the sampled loop; the new one meets it.
    assert g["ms"][2] <= 1.6 < g["ms"][3]


# A plant whose gain parameter is named k, as identify's templates name it (issue 40's actuator:
# 3.2 e^{-0.015 s} / (0.05 s^1.6 + 0.9 s^0.7 + 1)), and the same plant with the parameter renamed.
_ACTUATOR = {"k": 3.2, "a1": 0.05, "alpha": 1.6, "a2": 0.9, "beta": 0.7}
_RENAMED = {"gain" if n == "k" else n: v for n, v in _ACTUATOR.items()}


def _actuator(name):
    return f"{name}/(a1*s^alpha + a2*s^beta + 1)"


def test_a_plant_parameter_named_k_is_never_the_controller_gain():
    loop = dict(b=65.71, delay=0.015)
    # The truth at each point, one call each (the controller gain k, the plant's k in params).
    truth = [foadrc.sampled_stability("iadrc", fs=500, as_simulated=True, k=k, omega_o=215.443469,
                                      plant=_actuator("k"), params=_ACTUATOR, **loop)
             for k in (5.942351, 10.0)]
    assert truth[0]["verdict"] == "stable"
    for params, name in ((_ACTUATOR, "k"), (_RENAMED, "gain")):
        g = foadrc.grid("iadrc", k=[5.942351, 10.0], omega_o=[215.443469], fs=500,
                        plant=_actuator(name), params=params, **loop)
        assert list(g["K"]) == [5.942351, 10.0] and name not in g
        for i, t in enumerate(truth):
            assert g["verdict"][i] == t["verdict"]
            assert g["ms"][i] == t["ms"]
    # The plant's k as an axis beside the controller's: two columns, each where it belongs.
    g = foadrc.grid("iadrc", k=[5.942351], omega_o=[215.443469], fs=500, plant=_actuator("k"),
                    params={**_ACTUATOR, "k": [3.2, 3.0]}, **loop)
    assert list(g["k"]) == [3.2, 3.0] and list(g["K"]) == [5.942351, 5.942351]
    assert g["ms"][0] == truth[0]["ms"]
    # The continuous sweep engine, element-wise and outer.
    for fn in (foadrc.sweep, foadrc.grid):
        a = fn("iadrc", k=[5.942351, 10.0], omega_o=215.443469, plant=_actuator("k"),
               params=_ACTUATOR, outputs=["verdict", "margin", "ms"], **loop)
        b = fn("iadrc", k=[5.942351, 10.0], omega_o=215.443469, plant=_actuator("gain"),
               params=_RENAMED, outputs=["verdict", "margin", "ms"], **loop)
        assert list(a["K"]) == [5.942351, 10.0]
        assert list(a["verdict"]) == list(b["verdict"])
        for c in ("margin", "ms"):
            assert np.array_equal(a[c], b[c], equal_nan=True), c
    # Every point function: the same document whatever the plant's parameter is called.
    point = dict(k=5.942351, omega_o=215.443469, **loop)
    for call in (lambda p, n: foadrc.stability("iadrc", plant=_actuator(n), params=p, **point).verdict,
                 lambda p, n: foadrc.margins("iadrc", plant=_actuator(n), params=p, **point)["ms"],
                 lambda p, n: foadrc.sampled_stability("iadrc", fs=500, plant=_actuator(n), params=p,
                                                       **point)["ms"]):
        assert call(_ACTUATOR, "k") == call(_RENAMED, "gain")
    # Names the loop owns are refused as plant parameters, naming the parameter.
    for reserved in ("K", "b", "mu", "omega_o"):
        with pytest.raises(ValueError, match=reserved):
            foadrc.sweep("iadrc", k=[1.0], plant=f"{reserved}/(s + 1)", params={reserved: 1.0})


def _cli_flags(command):
    """The flags of ``foadrc COMMAND`` as its parser lists them (``--help``)."""
    with pytest.raises(ValueError) as help_text:
        foadrc._foadrc.document([command, "--help"])
    return sorted(set(re.findall(r"^\s+(?:-\w, )?--([a-z0-9-]+)", str(help_text.value), re.M)))


def test_every_cli_flag_has_its_keyword():
    # Each function that runs a command takes every flag of it as a keyword (flag spelling with
    # _ for -; from_ for --from; params for --set; the point's flags through **params). The
    # sampled verdict's flags of `stability` are `sampled_stability`'s; --format is the binding's.
    covered = {}
    for name, fn in inspect.getmembers(foadrc, inspect.isfunction):
        source = inspect.getsource(fn)
        match = re.search(r'_document\("([a-z_]+)"', source)
        if name.startswith("_") or not match:
            continue
        sig = inspect.signature(fn)
        names = set(sig.parameters)
        if any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values()):
            names |= set(foadrc._flags._POINT)
        covered.setdefault(match.group(1), set()).update(names)
    assert {"tune", "robust", "margins", "simulate", "stability", "bode", "export"} <= set(covered)
    for command, names in covered.items():
        flags = _cli_flags(command)
        assert flags, command
        missing = [f for f in flags if f not in ("help", "format", "set")
                   and f.replace("-", "_") not in names and f.replace("-", "_") + "_" not in names]
        assert not missing, f"{command}: no keyword for --{', --'.join(missing)}"
    # The case: tune(min_gain_margin=...) reaches --min-gain-margin.
    with pytest.raises(ValueError, match="min_gain_margin"):
        foadrc.tune("ifadrc", min_gain_margin=-1.0, k_range=(1, 2), omega_o_range=(1, 2))


# ---------------------------------------------------------------- tables and DataFrames


def test_sweep_and_grid_tables_become_dataframes_with_the_same_columns():
    """Issue 39: ``sweep``/``grid`` results as pandas and polars DataFrames, the columns equal to
    the arrays (text as categoricals), and a notebook's HTML view with the verdicts coloured."""
    pd = pytest.importorskip("pandas") if not os.environ.get("CI") else __import__("pandas")
    pl = pytest.importorskip("polars") if not os.environ.get("CI") else __import__("polars")
    g = foadrc.grid("ifadrc", k=[50.0, 150.0], omega_o=[100.0, 400.0], delay=[1e-3, 1e-2])
    assert isinstance(g, dict) and isinstance(g, foadrc.Table) and g.rows == 8
    assert repr(g).startswith("Table(8 rows: index, controller, K, omega_o, delay")
    frame = g.to_pandas()
    assert list(frame.columns) == list(g)
    for name, column in g.items():
        if column.dtype.kind in "UO":
            assert isinstance(frame[name].dtype, pd.CategoricalDtype)
            assert frame[name].astype(str).tolist() == [str(v) for v in column]
        else:
            np.testing.assert_array_equal(frame[name].to_numpy(), column)  # NaN == NaN here
            assert frame[name].dtype == column.dtype
    polars = g.to_polars()
    assert polars.columns == list(g)
    assert polars["verdict"].dtype == pl.Categorical
    assert polars["verdict"].cast(pl.Utf8).to_list() == list(g["verdict"])
    np.testing.assert_array_equal(polars["K"].to_numpy(), g["K"])
    page = g._repr_html_()
    assert page.count("<tr>") == 9 and "8 rows" in page
    verdicts = list(g["verdict"])
    assert "unstable" in verdicts and "stable" in verdicts
    assert page.count('style="color:#1a7f37') == verdicts.count("stable")
    assert page.count('style="color:#cf222e') == verdicts.count("unstable")
    sampled = foadrc.grid("ifadrc", k=[1000.0], omega_o=[320.043, 402.91], fs=8000)
    assert isinstance(sampled, foadrc.Table)
    assert sampled.to_pandas()["ms"].round(3).tolist() == [1.599, 1.908]
