"""Issue 39: ``Plant``, ``Loop`` and the result objects: each method equal to the package's
function on the same point (and so to the CLI's JSON), an identified plant feeding a loop, the
figures' drawn data equal to the results' arrays (Agg backend), and bad input named."""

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


def pyplot():
    """matplotlib with the Agg backend: a failure in CI (the plot extra is installed), a loud
    skip elsewhere."""
    try:
        import matplotlib
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("matplotlib is missing (pip install './python[plot]')")
        pytest.skip("SKIPPED LOUDLY: no matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


LOOP = foadrc.Loop("ifadrc", mu=0.8, K=1000.0, omega_o=320.0, fs=8000.0, u_max=15.0)


def test_loop_methods_are_the_functions_on_the_loops_point():
    point = dict(mu=0.8, k=1000.0, omega_o=320.0)
    assert LOOP.kwargs() == point
    assert LOOP.stability().to_dict() == foadrc.stability("ifadrc", **point).to_dict()
    margins = LOOP.margins()
    assert isinstance(margins, foadrc.Margins) and isinstance(margins, dict)
    assert margins.to_dict() == foadrc.margins("ifadrc", **point)
    assert margins.ms == margins["ms"]
    step = LOOP.step(t_end=0.02)
    assert isinstance(step, foadrc.Response) and isinstance(step.t, np.ndarray)
    same = foadrc.simulate("ifadrc", t_end=0.02, fs=8000.0, u_max=15.0, **point)
    np.testing.assert_array_equal(step.y, same["y"])
    assert step.to_dict()["params"]["u_max"] == 15.0
    assert isinstance(step.to_dict()["y"], list)  # the CLI's JSON, not arrays


def test_to_dict_is_the_cli_document():
    if not CLI.exists():
        if os.environ.get("CI"):
            pytest.fail(f"the foadrc CLI is missing at {CLI}")
        pytest.skip(f"SKIPPED LOUDLY: no foadrc CLI at {CLI}")
    flags = ["--controller", "ifadrc", "--mu", "0.8", "--k", "1000", "--omega-o", "320"]
    for method, command in ((LOOP.margins, ["margins"]), (LOOP.bode, ["bode"])):
        out = subprocess.run([str(CLI), *command, *flags, "--format", "json"], check=True,
                             capture_output=True, text=True).stdout
        assert method().to_dict() == json.loads(out), command


def test_an_identified_plant_feeds_a_loop_and_its_box_a_proof():
    data = np.loadtxt(LOG, delimiter=",", skiprows=2)
    fit = foadrc.identify(data[:, 0], data[:, 1], data[:, 2])
    assert isinstance(fit, foadrc.Identified)
    plant = fit.plant
    assert plant.expression == "k/(T*s^alpha + 1)" and plant.delay == 0.94
    assert plant.params == {"k": 2.5014, "T": 118.7, "alpha": 1.2}
    assert set(fit.uncertain) == {"k", "T", "alpha", "delay"}
    loop = foadrc.Loop("ifadrc", plant=plant, mu=1.2, b=0.0208333, K=0.085155, omega_o=0.063096)
    proof = loop.robust(fit.uncertain)
    by_function = foadrc.robust("ifadrc", mu=1.2, b=0.0208333, k=0.085155, omega_o=0.063096,
                                **foadrc.plant_kwargs(fit))
    assert proof.to_dict() == by_function.to_dict()
    assert proof.verdict == "robustly stable"


def test_a_tuned_design_is_a_loop():
    design = foadrc.Loop("ifadrc", fs=8000.0).tune(grid=3, quiet=True)
    assert isinstance(design, foadrc.Design)
    loop = design.loop()
    assert (loop.K, loop.omega_o) == (design.K, design.omega_o)
    assert loop.stability().verdict == "stable"


def test_the_step_figure_draws_the_response_and_shades_the_limits():
    plt = pyplot()
    step = LOOP.step(t_end=0.02)
    ax_y, ax_u = step.plot()
    np.testing.assert_array_equal(ax_y.lines[0].get_xdata(), step.t)
    np.testing.assert_array_equal(ax_y.lines[0].get_ydata(), step.y)
    np.testing.assert_array_equal(ax_u.lines[0].get_ydata(), step.u)
    spans = []
    for patch in ax_u.patches:  # a Rectangle (matplotlib >= 3.9) or a Polygon
        ys = (patch.get_xy()[:, 1] if hasattr(patch, "get_xy") and not hasattr(patch, "get_height")
              else np.array([patch.get_y(), patch.get_y() + patch.get_height()]))
        spans.append((float(ys.min()), float(ys.max())))
    spans.sort()
    assert len(spans) == 2 and spans[0][1] == -15.0 and spans[1][0] == 15.0, spans
    assert max(step.u) <= 15.0 and max(step.u) == 15.0  # the limit is reached and held
    plt.close("all")


def test_the_bode_figure_draws_the_response():
    plt = pyplot()
    fig, ax = plt.subplots(2, 1)
    bode = LOOP.bode()
    back = bode.plot(ax=ax)
    assert back[0] is ax[0]
    np.testing.assert_array_equal(ax[0].lines[0].get_xdata(), bode.omega)
    np.testing.assert_array_equal(ax[0].lines[0].get_ydata(), bode.magnitude_db)
    np.testing.assert_array_equal(ax[1].lines[0].get_ydata(), bode.phase_deg)
    assert ax[0].get_xscale() == "log"
    path = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / f"foadrc-bode-{os.getpid()}.png"
    fig.savefig(path)
    assert path.stat().st_size > 10_000
    with pytest.raises(ValueError, match="ax"):
        bode.plot(ax=[ax[0]])
    plt.close("all")


@pytest.mark.parametrize("fs", [None, 8000.0])
def test_the_nyquist_curve_touches_the_ms_circle(fs):
    """An independent check of the curve: its distance to -1 is never below 1/Ms (Ms is the
    peak of |S| = 1/|1 + L|, from ``margins`` or the certified sampled verdict) and comes
    within 1 % of it on the grid; the continuous curve is built from the plant's and the
    feedback law's responses (a plant delay of 0.2 ms puts the peak at 8.7 krad/s), the sampled
    one is the sampled loop's own."""
    plt = pyplot()
    omega = np.logspace(0, np.log10(np.pi * 8000 * 0.999), 4000)
    loop = LOOP if fs is not None else LOOP.replace(plant=foadrc.Plant(delay=2e-4))
    n = loop.nyquist(omega=omega, fs=fs)
    distance = np.abs(n.re + 1j * n.im + 1.0)
    assert distance.min() >= (1.0 / n.ms) * (1 - 1e-6), (distance.min(), 1 / n.ms)
    assert distance.min() <= (1.0 / n.ms) * 1.01, (distance.min(), 1 / n.ms)
    ax = n.plot()
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), n.re)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), n.im)
    circle = [line for line in ax.lines if line.get_label().startswith("|1 + L|")][0]
    radius = np.hypot(circle.get_xdata() + 1.0, circle.get_ydata())
    np.testing.assert_allclose(radius, 1.0 / n.ms, rtol=1e-12)
    plt.close("all")


def test_the_root_figure_shows_the_sector():
    plt = pyplot()
    s = LOOP.stability()
    ax = s.plot()
    roots = [line for line in ax.lines if line.get_label().startswith("roots")][0]
    np.testing.assert_array_equal(roots.get_xdata(), s.roots.real)
    np.testing.assert_array_equal(roots.get_ydata(), s.roots.imag)
    sector = ax.patches[0].get_xy()
    arc = sector[np.hypot(sector[:, 0], sector[:, 1]) > 0]
    angles = np.arctan2(arc[:, 1], arc[:, 0])
    threshold = s.to_dict()["threshold"]
    assert angles.min() == pytest.approx(-threshold) and angles.max() == pytest.approx(threshold)
    # Matignon: every root outside the shaded sector for a stable loop.
    assert np.all(np.abs(np.angle(s.roots)) > threshold)
    plt.close("all")


def test_a_map_colours_each_point_by_its_verdict():
    plt = pyplot()
    g = foadrc.grid("ifadrc", k=[50.0, 150.0], omega_o=[100.0, 400.0], delay=[1e-3, 1e-2])
    ax = g.plot("K", "omega_o")
    drawn = {c.get_label(): c.get_offsets() for c in ax.collections}
    for verdict, points in drawn.items():
        mask = g["verdict"] == verdict
        np.testing.assert_array_equal(points, np.column_stack([g["K"][mask], g["omega_o"][mask]]))
    assert sum(len(p) for p in drawn.values()) == g.rows
    assert ax.get_xscale() == "log"
    with pytest.raises(ValueError, match="column"):
        g.plot("K", "nothing")
    plt.close("all")


def test_bad_objects_are_named():
    with pytest.raises(TypeError, match="plant"):
        foadrc.Loop("ifadrc", plant="1/(s+1)")
    with pytest.raises(TypeError, match="K"):
        foadrc.Loop("ifadrc", K="150")
    with pytest.raises(ValueError, match="fs"):
        foadrc.Loop("ifadrc", fs=0.0)
    with pytest.raises(ValueError, match="params"):
        foadrc.Plant(params={"k": 1.0})
    with pytest.raises(TypeError, match=r"params\['k'\]"):
        foadrc.Plant("k/(s+1)", params={"k": "1"})
    with pytest.raises(ValueError, match="fs"):
        foadrc.Loop("ifadrc").sampled_stability()
    with pytest.raises(ValueError, match="controller"):
        foadrc.Loop("pid")
    assert repr(foadrc.Plant("k/(s+1)", params={"k": 2.0})) == "Plant('k/(s+1)', params={'k': 2.0})"


def test_the_design_notebook_runs_against_the_installed_package():
    """``python/examples/design.ipynb`` executed with nbclient (a kernel of this interpreter);
    its outputs stripped in git (checked here)."""
    try:
        import nbclient
        import nbformat
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("nbclient/nbformat are missing (pip install nbclient nbformat ipykernel)")
        pytest.skip("SKIPPED LOUDLY: no nbclient")
    path = ROOT / "python" / "examples" / "design.ipynb"
    notebook = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in notebook.cells if c.cell_type == "code"), "outputs stripped in git"
    os.environ["FOADRC_ROOT"] = str(ROOT)
    os.environ.pop("MPLBACKEND", None)  # the kernel's own inline backend: figures as outputs
    client = nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    text = "".join(o.get("text", "") for c in notebook.cells if c.cell_type == "code"
                   for o in c.outputs)
    assert "robustly stable" in text and "controller.c" in text, text
    images = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs
              if "image/png" in o.get("data", {})]
    assert len(images) >= 2


def test_the_examples_type_check_strictly_against_the_installed_package():
    """``mypy --strict`` on ``python/examples`` (the package's stubs and ``py.typed``), run from
    outside the repository so that ``import foadrc`` is the installed package."""
    import shutil
    import sys
    import tempfile

    if shutil.which("mypy") is None and subprocess.run([sys.executable, "-m", "mypy", "--version"],
                                                       capture_output=True).returncode != 0:
        if os.environ.get("CI"):
            pytest.fail("mypy is missing (pip install mypy)")
        pytest.skip("SKIPPED LOUDLY: no mypy")
    examples = sorted(str(p) for p in (ROOT / "python" / "examples").glob("*.py"))
    assert len(examples) >= 2
    with tempfile.TemporaryDirectory() as cache:
        done = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir", cache,
                               "--config-file", str(ROOT / "python" / "pyproject.toml"), *examples],
                              capture_output=True, text=True, cwd=cache)
    assert done.returncode == 0, done.stdout + done.stderr
