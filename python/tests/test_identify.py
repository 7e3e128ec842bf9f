"""``foadrc.identify`` on numpy arrays: the CLI's document on the same data (a CSV file), the
identified box certified by ``robust``, frequency data, and bad input named."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import foadrc

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = pathlib.Path(os.environ.get("FOADRC_BIN", ROOT / "target" / "release" / "foadrc"))
LOG = ROOT / "examples" / "data" / "thermal_step.csv"


def need_cli():
    """The CLI the documents are compared with: a failure in CI, a loud skip elsewhere."""
    if not CLI.exists():
        if os.environ.get("CI"):
            pytest.fail(f"the foadrc CLI is missing at {CLI}")
        pytest.skip(f"SKIPPED LOUDLY: no foadrc CLI at {CLI}")


def columns():
    data = np.loadtxt(LOG, delimiter=",", skiprows=2)  # the comment line and the header
    return data[:, 0], data[:, 1], data[:, 2]


def test_arrays_give_the_cli_document_on_the_file():
    need_cli()
    t, u, y = columns()
    doc = foadrc.identify(t, u, y)
    out = subprocess.run([str(CLI), "identify", "--data", str(LOG), "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    assert doc == json.loads(out)


def test_model_auto_gives_the_cli_structure_table():
    need_cli()
    t, u, y = columns()
    doc = foadrc.identify(t, u, y, model="auto")
    out = subprocess.run([str(CLI), "identify", "--data", str(LOG), "--model", "auto",
                          "--format", "json"], check=True, capture_output=True, text=True).stdout
    assert doc == json.loads(out)
    choice = doc["structure"]
    assert choice["chosen"] == "ffopdt"  # the log's own plant, 2.5 e^(-0.8 s)/(120 s^1.2 + 1)
    names = [c["name"] for c in choice["candidates"]]
    assert sorted(names) == ["ffopdt", "ffopdt-zero", "two-term", "two-term-zero"]
    bics = [c["bic"] for c in choice["candidates"]]
    assert bics == sorted(bics)
    kept = [c for c in choice["candidates"] if c["name"] == "ffopdt"][0]
    assert kept["profiled"] and kept["identifiable"]


def test_the_thermal_box_holds_the_truth_and_robust_proves_a_design_over_it():
    t, u, y = columns()
    doc = foadrc.identify(t, u, y)
    truth = {"k": 2.5, "T": 120.0, "alpha": 1.2, "delay": 0.8, "offset": 20.0}
    for e in doc["estimates"]:
        lo, hi = e["interval"]
        assert lo <= truth[e["name"]] <= hi, e
    assert doc["identifiable"] and doc["warnings"] == []
    assert doc["whiteness"]["white"]
    kwargs = foadrc.plant_kwargs(doc)
    assert kwargs["params"]["alpha"] == 1.2  # the simplest exponent in its interval
    r = foadrc.robust(k=0.039336, omega_o=0.125893, mu=1.2, b=0.0208333, **kwargs)
    assert r["verdict"] == "robustly stable"


def test_frequency_data_and_fixed_parameters():
    omega = np.logspace(-2, 1, 120)
    jw = (1j * omega) ** 0.9
    g = 3.0 / (4.0 * jw + 1.0)
    doc = foadrc.identify(omega=omega, response=g, model="k/(T*s^alpha + 1)")
    values = {e["name"]: e["value"] for e in doc["estimates"]}
    assert abs(values["k"] - 3.0) < 1e-9 and abs(values["alpha"] - 0.9) < 1e-9
    fixed = foadrc.identify(omega=omega, response=g, model="k/(T*s^alpha + 1)", fix={"alpha": 0.9})
    alpha = [e for e in fixed["estimates"] if e["name"] == "alpha"][0]
    assert alpha["fixed"] and alpha["interval_method"] == "fixed"


def test_bad_input_is_named():
    t, u, y = columns()
    with pytest.raises(ValueError, match="column y has 1499 values"):
        foadrc.identify(t, u, y[:-1])
    bad = y.copy()
    bad[10] = np.nan
    with pytest.raises(ValueError, match="column y, row 11: NaN"):
        foadrc.identify(t, u, bad)
    with pytest.raises(ValueError, match="alpha=1"):
        foadrc.identify(t, u, y, bounds={"alpha": (1.3, 1.9)}, init={"alpha": 1.0})
    with pytest.raises(TypeError, match="not both"):
        foadrc.identify(t, u, y, omega=t, response=y)
    with pytest.raises(TypeError, match="bounds"):
        foadrc.identify(t, u, y, bounds={"alpha": 1.0})
    # A constant input excites nothing at rest; (with offset "auto" a constant nonzero input
    # is a step from zero state, which the data may choose instead).
    with pytest.raises(ValueError, match="column u is constant"):
        foadrc.identify(t, np.ones_like(t), y, offset="free")
    with pytest.raises(ValueError, match="column u is constant"):
        foadrc.identify(t, np.zeros_like(t), y)


def test_a_joint_fit_of_a_log_with_itself_halves_the_variance():
    """Two copies of one log: the joint fit is the log's own fit (the same estimates), and
    every plant parameter's variance is halved, but for the residual variance's degrees of
    freedom: se_joint = se_alone sqrt((n - p) / (2 n - p - 1)), p the free parameters alone
    (the joint fit has one level more)."""
    need_cli()
    t, u, y = columns()
    alone = foadrc.identify(t, u, y, delay="free")
    doc = foadrc.identify(logs=[(t, u, y), (t, u, y)], delay="free")
    out = subprocess.run([str(CLI), "identify", "--data", str(LOG), "--data", str(LOG),
                          "--delay", "free", "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    assert doc == json.loads(out)
    assert [log["weight"] for log in doc["logs"]] == [1.0, 1.0]
    assert doc["consistency"]["consistent"]
    n, p = alone["samples"], len(alone["free"])
    factor = np.sqrt((n - p) / (2 * n - p - 1))
    by_name = {e["name"]: e for e in doc["estimates"]}
    for e in alone["estimates"]:
        if e["name"] == "offset":
            continue
        joint = by_name[e["name"]]
        assert joint["value"] == pytest.approx(e["value"], rel=1e-5)
        assert joint["standard_error"] == pytest.approx(e["standard_error"] * factor, rel=1e-3)
    for name in ("offset_1", "offset_2"):
        assert by_name[name]["value"] == pytest.approx(by_name_alone(alone, "offset"), abs=1e-6)
    with pytest.raises(TypeError, match="logs"):
        foadrc.identify(logs=[(t, u, y)])
    with pytest.raises(TypeError, match=r"logs\[1\]"):
        foadrc.identify(logs=[(t, u, y), (t, u)])


def by_name_alone(doc, name):
    return [e for e in doc["estimates"] if e["name"] == name][0]["value"]
