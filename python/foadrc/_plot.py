"""The results' figures, with matplotlib (an optional extra: ``pip install "./python[plot]"``).
Every function takes the axes to draw on (``None``: a new figure) and returns them; the lines'
data are the result's arrays, unchanged."""

from typing import Any, Dict, Optional, Sequence

import numpy as np


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError('plot() needs matplotlib: pip install "./python[plot]" (or matplotlib)') from e
    return plt


def _axes(ax: Any, count: int) -> Any:
    if ax is not None:
        if count > 1 and len(ax) != count:
            raise ValueError(f"invalid ax: expected {count} axes, got {len(ax)}")
        return ax
    plt = _pyplot()
    if count == 1:
        return plt.subplots()[1]
    return plt.subplots(count, 1, sharex=True)[1]


def response(r: Dict[str, Any], ax: Optional[Sequence[Any]]) -> Any:
    """``y`` and the reference, then ``u`` with the actuator's limits shaded."""
    ax_y, ax_u = _axes(ax, 2)
    t = r["t"]
    ax_y.plot(t, r["y"], label="y")
    reference = r.get("params", {}).get("reference")
    if reference is not None:
        ax_y.axhline(reference, color="0.5", linestyle="--", linewidth=0.8, label="reference")
    ax_y.set_ylabel("y")
    ax_y.legend(loc="best")
    ax_u.plot(t, r["u"], label="u (applied)")
    if "u_computed" in r:
        ax_u.plot(t, r["u_computed"], linestyle=":", label="u (computed)")
    params = r.get("params", {})
    u_max = params.get("u_max")
    if u_max is not None:
        u_min = params.get("u_min", -u_max)
        # Shade what the actuator cannot give: above u_max and below u_min.
        span = max(abs(u_max), abs(u_min), float(np.max(np.abs(r["u"]))), 1e-12)
        ax_u.axhspan(u_max, u_max + span, color="tab:red", alpha=0.12, label="beyond the limits")
        ax_u.axhspan(u_min - span, u_min, color="tab:red", alpha=0.12)
        ax_u.set_ylim(u_min - 0.1 * span, u_max + 0.1 * span)
    ax_u.set_ylabel("u")
    ax_u.set_xlabel("t (s)")
    ax_u.legend(loc="best")
    return ax_y, ax_u


def bode(b: Dict[str, Any], ax: Optional[Sequence[Any]], label: Optional[str]) -> Any:
    """Magnitude (dB) and phase (degrees) over a log frequency axis."""
    ax_m, ax_p = _axes(ax, 2)
    ax_m.semilogx(b["omega"], b["magnitude_db"], label=label)
    ax_p.semilogx(b["omega"], b["phase_deg"], label=label)
    ax_m.set_ylabel("magnitude (dB)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_xlabel("omega (rad/s)")
    for a in (ax_m, ax_p):
        a.grid(True, which="both", linewidth=0.3)
    if label is not None:
        ax_m.legend(loc="best")
    return ax_m, ax_p


def nyquist(n: Dict[str, Any], ax: Optional[Any]) -> Any:
    """``L(j omega)`` and its mirror, the unit circle, -1, and the Ms circle around -1."""
    a = _axes(ax, 1)
    a.plot(n["re"], n["im"], label="L(j omega)")
    a.plot(n["re"], -np.asarray(n["im"]), linestyle="--", color="0.6", label="omega < 0")
    theta = np.linspace(0.0, 2.0 * np.pi, 361)
    a.plot(np.cos(theta), np.sin(theta), color="0.8", linewidth=0.8, label="|L| = 1")
    ms = n.get("ms")
    if ms is not None and np.isfinite(ms) and ms > 0:
        r = 1.0 / ms
        a.plot(-1.0 + r * np.cos(theta), r * np.sin(theta), color="tab:red", linewidth=0.8,
               label=f"|1 + L| = 1/Ms (Ms = {ms:.3g})")
    a.plot([-1.0], [0.0], "r+", markersize=10, label="-1")
    a.set_xlabel("Re L")
    a.set_ylabel("Im L")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(loc="best")
    return a


def roots(s: Any, ax: Optional[Any]) -> Any:
    """The roots in ``w = s^(1/q)`` and Matignon's sector ``|arg w| <= pi/(2q)`` (shaded: a root
    there is an unstable pole)."""
    a = _axes(ax, 1)
    w = np.asarray(s.roots)
    threshold = s.to_dict().get("threshold")
    reach = 1.2 * float(np.max(np.abs(w))) if w.size else 1.0
    if threshold is not None:
        angles = np.linspace(-threshold, threshold, 50)
        xs = np.concatenate([[0.0], reach * np.cos(angles), [0.0]])
        ys = np.concatenate([[0.0], reach * np.sin(angles), [0.0]])
        a.fill(xs, ys, color="tab:red", alpha=0.12, label=f"|arg w| <= pi/(2q) = {threshold:.4g}")
    a.plot(w.real, w.imag, "x", label=f"roots ({s.verdict})")
    a.axhline(0.0, color="0.7", linewidth=0.5)
    a.axvline(0.0, color="0.7", linewidth=0.5)
    a.set_xlabel("Re w")
    a.set_ylabel("Im w")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(loc="best")
    return a


_VERDICT_COLOURS = {"stable": "tab:green", "robustly stable": "tab:green", "unstable": "tab:red",
                    "not robustly stable": "tab:red", "marginal": "tab:orange",
                    "undecided": "tab:orange", "error": "0.5"}


def stability_map(table: Dict[str, np.ndarray], x: str, y: str, column: str, ax: Optional[Any],
                  log: bool) -> Any:
    """Each row at ``(x, y)`` coloured by ``column`` (verdicts by their meaning; numbers by a
    colour map), axes logarithmic when ``log`` and the values are positive."""
    a = _axes(ax, 1)
    for name in (x, y, column):
        if name not in table:
            raise ValueError(f"invalid column {name!r}: the table has {list(table)}")
    xs, ys, values = table[x], table[y], table[column]
    if values.dtype.kind in "UO":
        for verdict in sorted({str(v) for v in values}):
            mask = np.array([str(v) == verdict for v in values])
            a.scatter(xs[mask], ys[mask], s=12, marker="s", label=verdict,
                      color=_VERDICT_COLOURS.get(verdict))
        a.legend(loc="best", title=column)
    else:
        points = a.scatter(xs, ys, c=values, s=12, marker="s")
        a.figure.colorbar(points, ax=a, label=column)
    if log and np.all(xs > 0):
        a.set_xscale("log")
    if log and np.all(ys > 0):
        a.set_yscale("log")
    a.set_xlabel(x)
    a.set_ylabel(y)
    return a
