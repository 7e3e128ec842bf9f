"""The implementation of the package ``foadrc`` (its public names are re-exported there)."""

from __future__ import annotations

import json
import math
import numbers
from typing import cast, Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._results import Bode, Design, Identified, Margins, Response, Result, Robust
from ._table import Table

from . import _foadrc


__version__: str = _foadrc.library_version()

#: The three controllers of the paper.
CONTROLLERS = ("iadrc", "fadrc", "ifadrc")

#: Columns ``sweep`` and ``grid`` can compute (the CLI's ``--outputs``); the robustness figures
#: (from ``gain_margin_db`` on) cost ~0.1-1 ms per point and are computed only when asked for.
OUTPUTS = tuple(_foadrc.OUTPUTS)  # the engine's list (foadrc::sweep::spec::OUTPUTS)

#: The default sweep columns (those of ``foadrc sweep`` without ``--outputs``).
DEFAULT_OUTPUTS = OUTPUTS[: _foadrc.DEFAULT_OUTPUTS]

Number = Union[int, float, np.floating, np.integer]
ArrayLike = Union[Number, Sequence[float], np.ndarray]

from ._flags import (  # noqa: F401 (the names the functions use)
    _BASE,
    _RESERVED,
    _SWEEPABLE,
    _bound,
    _document,
    _output,
    _point,
    _pythonic,
    _ranges,
    _words,
)


def _controller(controller: Any) -> str:
    if not isinstance(controller, str):
        raise TypeError(f"invalid controller: expected one of {CONTROLLERS}, got {type(controller).__name__}")
    if controller not in CONTROLLERS:
        raise ValueError(f"invalid controller = {controller!r}: expected one of {', '.join(CONTROLLERS)}")
    return controller


def _complex(items: Iterable[Dict[str, float]]) -> np.ndarray:
    def part(x: Optional[float]) -> float:
        return math.nan if x is None else x  # JSON null: a value that overflowed

    return np.array([complex(part(r["re"]), part(r["im"])) for r in items], dtype=np.complex128)


def derive(controller: str, *, mu: Union[float, str, None] = None, q_max: Optional[int] = None,
           plant: Optional[str] = None, delay: Optional[float] = None) -> List[Tuple[int, str]]:
    """The closed-loop characteristic polynomial in ``w = s^(1/q)`` (eq. 15 for IFADRC):
    ``[(power, coefficient), ...]``, highest power first, coefficients as symbolic text
    (``"a0*b + b0*beta1"``), exactly as ``foadrc derive --format json`` prints them.
    """
    doc = _document("derive", {"controller": _controller(controller), "mu": mu, "q_max": q_max,
                               "plant": plant, "delay": delay})
    return [(int(t["power"]), str(t["coefficient"])) for t in doc["terms"]]


class Stability:
    """The certified verdict of one loop (``foadrc stability``).

    Attributes: ``verdict`` (``"stable"``, ``"unstable"`` or ``"marginal"``), ``margin`` (rad,
    the sector margin ``min |arg w| - pi/(2q)``; ``None`` with a delay), ``margin_s``,
    ``roots`` (complex128, the roots in ``w``), ``error_bounds`` (float64, each root's
    certified inclusion radius), ``unstable_count``, ``certified``, ``zero_roots``,
    ``poles_s`` (complex128, principal-sheet poles in ``s``), ``method``, ``notes``; with a delay
    no roots (empty arrays) but the argument-principle count, ``critical_delay`` and
    ``method = "argument-principle"``. ``to_dict()`` is the CLI's JSON document.
    """

    def __init__(self, doc: Dict[str, Any]):
        self._doc = doc
        delayed = "roots" not in doc
        self.verdict: str = doc["verdict"]
        self.certified: bool = bool(doc.get("certified", doc.get("unstable_count_winding") is not None))
        if delayed:
            free = doc.get("delay_free", {})
            self.margin: Optional[float] = None
            self.margin_s: Optional[float] = None
            self.roots = np.zeros(0, dtype=np.complex128)
            self.error_bounds = np.zeros(0, dtype=np.float64)
            self.poles_s = np.zeros(0, dtype=np.complex128)
            self.unstable_count: int = int(doc.get("unstable_count_winding") or 0)
            self.zero_roots: int = 0
            self.method: str = "argument-principle"
            self.critical_delay: Optional[float] = doc.get("critical_delay")
            self.delay_free_margin: Optional[float] = free.get("margin")
        else:
            self.margin = doc.get("margin")
            self.margin_s = doc.get("margin_s")
            self.roots = _complex(doc["roots"])
            self.error_bounds = np.array([r["error_bound"] for r in doc["roots"]], dtype=np.float64)
            self.poles_s = _complex(doc["poles_s"])
            self.unstable_count = int(doc["unstable_count_eig"])
            self.zero_roots = int(doc["zero_roots"])
            self.method = doc["method"]
            self.critical_delay = None
            self.delay_free_margin = self.margin
        self.notes: List[str] = list(doc.get("notes", []))

    def plot(self, ax: Any = None) -> Any:
        """The roots in ``w`` and Matignon's sector ``|arg w| <= pi/(2q)`` shaded (matplotlib);
        returns the axes."""
        from . import _plot

        return _plot.roots(self, ax)

    def to_dict(self) -> Dict[str, Any]:
        """The document ``foadrc stability --format json`` prints for the same inputs."""
        return cast(Dict[str, Any], json.loads(json.dumps(self._doc)))

    def __repr__(self) -> str:
        margin = "n/a" if self.margin is None else f"{self.margin:.6g} rad"
        return (f"Stability(verdict={self.verdict!r}, margin={margin}, "
                f"unstable_count={self.unstable_count}, certified={self.certified}, "
                f"roots={len(self.roots)})")


def stability(controller: str = "ifadrc", *, method: Optional[str] = None, **params: Any) -> Stability:
    """Certified roots of the characteristic polynomial, Matignon's verdict ``|arg w| > pi/(2q)``
    and its margin in radians, poles in ``s``; with ``delay > 0`` the argument-principle verdict
    and the critical delay. ``method``: ``None`` (automatic: companion up to degree 120 in ``w``,
    the route in ``s`` beyond), ``"companion"`` (faer eigenvalues, the reference), ``"sparse"``
    (the sweeps' fast path) or ``"argument"`` (the route in ``s``: certified counts, no roots in
    ``w``, cost independent of ``q``). Keywords: ``mu, a0, b0, b, k, omega_o, beta1, beta2,
    q_max, plant, delay``.

    >>> s = stability("ifadrc", k=150, omega_o=400)
    >>> s.verdict, round(s.margin, 6), s.roots.dtype
    ('stable', 0.302845, dtype('complex128'))
    """
    opts = {"controller": _controller(controller), **_point(params), "method": method}
    return Stability(_document("stability", opts))


def sampled_stability(controller: str = "ifadrc", *, fs: float = 8000.0, method: str = "gl",
                      order: Optional[int] = None, band: Union[Tuple[float, float], str, None] = None,
                      memory: Optional[int] = None, precision: Optional[str] = None,
                      as_simulated: bool = False, **params: Any) -> Result:
    """The certified verdict of the *sampled* loop (``foadrc stability --fs``): the exported
    controller (``method`` ``"gl"``, ``"oustaloup"`` or ``"cfe"``, its ``order``, ``band``, GL
    ``memory`` and ``precision`` ``"f64"``/``"f32"``; or ``as_simulated=True`` for ``simulate``'s
    own controller) against the plant held by a zero-order hold, by the discrete Nyquist
    criterion: ``verdict``, ``unstable_count``, ``certified``, the margins
    (``phase_margin_deg``, ``gain_margin_db``, ``delay_margin`` in s and
    ``delay_margin_samples``, ``ms``) and every crossing, as the CLI's JSON document.

    >>> v = sampled_stability("ifadrc", fs=8000, method="cfe")
    >>> v["verdict"], v["unstable_count"]
    ('unstable', 1)
    """
    return Result(_document("stability", {"controller": _controller(controller), **_point(params),
                                          "fs": fs, "method": method, "order": order, "band": band,
                                          "memory": memory, "precision": precision,
                                          "as_simulated": as_simulated}))


def export(controller: str = "ifadrc", out: str = "controller", *, fs: Optional[float] = None,
           method: Optional[str] = None, order: Optional[int] = None, band: Union[Tuple[float, float], str, None] = None,
           memory: Optional[int] = None, precision: Optional[str] = None,
           t_end: Optional[float] = None, u_max: Optional[float] = None,
           u_min: Optional[float] = None, rate_max: Optional[float] = None,
           **params: Any) -> Dict[str, Any]:
    """Write the discrete controller for a target into ``out`` (``foadrc export``):
    ``controller.h``, ``controller.c`` (C99), ``controller.rs`` (``no_std``) and
    ``coefficients.json``; returns the CLI's document (the files, the state size, the GL
    truncation bound and the step response re-run with the exported controller in the loop).
    ``u_max``, ``u_min`` (default ``-u_max``) and ``rate_max`` (per second) are clamped in the
    exported step exactly as ``simulate`` clamps, the observer fed the applied ``u``."""
    if not isinstance(out, str) and not hasattr(out, "__fspath__"):
        raise TypeError(f"invalid out: expected the directory to write the controller into, got {out!r}")
    out = str(out.__fspath__()) if hasattr(out, "__fspath__") else out
    return _document("export", {"controller": _controller(controller), **_point(params),
                                "fs": fs, "method": method, "order": order, "band": band,
                                "memory": memory, "precision": precision, "t_end": t_end,
                                "out": out, "u_max": u_max, "u_min": u_min,
                                "rate_max": rate_max})


def margins(controller: str = "ifadrc", *, fs: Optional[float] = None, hold: bool = False,
            **params: Any) -> Margins:
    """Gain, phase and delay margins at every crossing, Ms, Mt, bandwidth and noise gain of the
    continuous loop (``foadrc margins``), as its JSON document. ``fs`` adds the noise gain at the
    Nyquist frequency and leaves the margins alone; with ``hold=True`` the zero-order hold's
    ``T/2 = 1/(2 fs)`` is added to the plant's delay (the reading ``tune`` constrains). The
    certified margins of the sampled loop are ``sampled_stability``'s.

    >>> m = margins("ifadrc", delay=2e-4)
    >>> round(m["critical_delay"] - 2e-4 - m["delay_margin"], 15)
    0.0
    """
    if hold and fs is None:
        raise ValueError("invalid hold: the hold's T/2 needs a sampling rate fs")
    return Margins(_document("margins", {"controller": _controller(controller), **_point(params),
                                         "fs": fs, "hold": bool(hold)}))


def _arrays(doc: Dict[str, Any], names: Iterable[str]) -> Dict[str, Any]:
    for name in names:
        if name in doc and isinstance(doc[name], list):
            doc[name] = np.array(doc[name], dtype=np.float64)
    return doc


def _omega(omega: Any) -> Optional[str]:
    if omega is None or isinstance(omega, str):
        return omega
    values = np.asarray(omega, dtype=np.float64)
    if values.ndim != 1 or values.size == 0:
        raise ValueError("invalid omega: expected a non-empty 1-D array of frequencies in rad/s")
    return ",".join(repr(float(x)) for x in values)


def bode(controller: str = "ifadrc", object: str = "compensated", *, omega: Any = None,
         fs: Optional[float] = None, png: Optional[str] = None, svg: Optional[str] = None,
         **params: Any) -> Bode:
    """Frequency response of a derived transfer function (``foadrc bode``): ``omega`` (rad/s),
    ``magnitude_db``, ``phase_deg`` (unwrapped) as numpy arrays. ``omega``: an array, a
    ``"lo:hi:n"`` log grid, or ``None`` for the CLI's default. ``fs``: the sampled loop at that
    rate, ``object`` ``"loop"`` (the loop gain at the plant input) or ``"plant"`` (the held
    plant), with ``re`` and ``im`` too, frequencies up to ``pi fs``. ``png``/``svg``: paths the
    CLI's figure is also written to.
    """
    doc = _document("bode", {"controller": _controller(controller), "object": object,
                             **_point(params), "omega": _omega(omega), "fs": fs,
                             "png": png, "svg": svg})
    return Bode(doc)


def mse(controller: str = "ifadrc", *, omega: Any = None, target: Optional[str] = None,
        png: Optional[str] = None, svg: Optional[str] = None, **params: Any) -> Dict[str, Any]:
    """The mismatch ``Delta = 1 - j w G_o(j w)`` of the compensated object and its MSE
    ``|Delta|^2`` (``foadrc mse``), arrays as numpy arrays; ``png``/``svg`` as in ``bode``."""
    doc = _document("mse", {"controller": _controller(controller), "target": target,
                            **_point(params), "omega": _omega(omega), "png": png, "svg": svg})
    return _arrays(doc, ("omega", "delta_re", "delta_im", "mse", "magnitude_db", "phase_deg"))


def _noise(noise: Any) -> Optional[str]:
    """``noise`` as ``SD`` or ``SD:SEED``: a number, an ``(sd, seed)`` pair, or the text."""
    if noise is None or isinstance(noise, str):
        return noise
    if isinstance(noise, (tuple, list)):
        if len(noise) != 2:
            raise TypeError(f"invalid noise: expected sd or an (sd, seed) pair, got {noise!r}")
        sd, seed = noise
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
            raise TypeError(f"invalid noise: the seed is an integer, got {seed!r}")
        return f"{_bound('noise', sd)}:{int(seed)}"
    return _bound("noise", noise)


def simulate(controller: str = "ifadrc", *, t_end: Optional[float] = None, fs: Optional[float] = None,
             method: Optional[str] = None, order: Optional[int] = None, band: Union[Tuple[float, float], str, None] = None,
             disturbance: Optional[str] = None, reference: Optional[float] = None,
             continuous: bool = False, u_max: Optional[float] = None,
             u_min: Optional[float] = None, rate_max: Optional[float] = None,
             observer_input: Optional[str] = None, load: Optional[str] = None,
             noise: Union[float, Tuple[float, int], str, None] = None,
             png: Optional[str] = None, svg: Optional[str] = None,
             **params: Any) -> Response:
    """Step response of the sampled loop (exact plant, discrete controller) or of the continuous
    one (``foadrc simulate``): ``t``, ``y``, ``u`` as numpy arrays and the metrics.

    ``u_max``, ``u_min`` (default ``-u_max``) and ``rate_max`` (per second) limit the applied
    ``u`` (``u_computed`` and ``limits`` in the result say where); the observer is fed the
    applied ``u`` (``observer_input="computed"`` shows the windup without it). ``load`` is a
    disturbance at the plant input (``"step:T0:AMP"``, ``"sine:AMP:OMEGA"``, ``"file:PATH"``),
    ``disturbance`` the eq. 2 one; either gives ``rejection`` (IAE, peak deviation, recovery).
    ``noise`` (an SD, or ``(sd, seed)``) is white sensor noise: ``noise["u_rms"]`` beside the
    sampled loop's prediction ``noise["u_rms_predicted"]``. ``png``/``svg`` as in ``bode``.

    >>> r = simulate(u_max=15.0, t_end=0.3)
    >>> r["limits"]["fraction"] > 0 and r["metrics"]["overshoot_percent"] < 1
    True
    """
    doc = _document("simulate", {"controller": _controller(controller), **_point(params),
                                 "t_end": t_end, "fs": fs, "method": method, "order": order,
                                 "band": band, "disturbance": disturbance, "reference": reference,
                                 "continuous": continuous, "u_max": u_max, "u_min": u_min,
                                 "rate_max": rate_max, "observer_input": observer_input,
                                 "load": load, "noise": _noise(noise), "png": png, "svg": svg})
    return Response(doc)


def boundary(controller: str = "ifadrc", *, vary: str, from_: float, to: float,
             samples: Optional[int] = None, on: Optional[str] = None, **params: Any) -> Dict[str, Any]:
    """Critical values of one parameter (``foadrc boundary``): every change of verdict (or, with
    ``on="ms=1.6"``, of a limit on a figure) in ``[from_, to]``, bisected to 1e-9 relative."""
    return _document("boundary", {"controller": _controller(controller), "vary": vary,
                                  "from": from_, "to": to, "samples": samples, "on": on,
                                  **_point(params)})


def tune(controller: str = "ifadrc", *,
         uncertain: Union[str, Sequence[str], Dict[str, Tuple[float, float]], None] = None,
         objective: Optional[str] = None,
         k_range: Union[Tuple[float, float], str, None] = None,
         omega_o_range: Union[Tuple[float, float], str, None] = None, max_ms: Union[float, str, None] = None,
         min_phase_margin: Union[float, str, None] = None,
         min_delay_margin: Union[float, str, None] = None,
         min_gain_margin: Union[float, str, None] = None,
         max_noise_gain: Union[float, str, None] = None, fs: Optional[float] = None,
         t_end: Optional[float] = None, sampled_margin: Optional[float] = None,
         continuous: bool = False, grid: Optional[int] = None, box_points: Optional[int] = None,
         max_effort: Union[float, str, None] = None, max_overshoot: Union[float, str, None] = None,
         max_undershoot: Union[float, str, None] = None, u_max: Optional[float] = None,
         u_min: Optional[float] = None, rate_max: Optional[float] = None,
         at_omega_o: Optional[float] = None, quiet: bool = False,
         b_range: Union[Tuple[float, float], str, None] = None,
         mu_range: Union[Tuple[float, float], str, None] = None,
         **params: Any) -> Design:
    """A design one would ship (``foadrc tune``): ``K`` and ``omega_o`` optimising the objective
    (settling, bandwidth, itae, rejection of a unit load step, or the sector margin) over the
    uncertainty box under the limits (Ms, phase margin, delay margin, noise gain; on the sampled
    step ``max_effort`` (peak ``|u|``), ``max_overshoot``, ``max_undershoot`` (percent);
    ``"none"`` lifts one), with every limit's worst value, its slack and the active ones.
    ``u_max``, ``u_min``, ``rate_max`` put the actuator's limits in every simulated run;
    ``min_gain_margin`` (dB) bounds the gain margin (a withheld one does not meet it);
    ``at_omega_o``: where the stable K range is reported (default: the best omega_o);
    ``quiet=True`` silences the progress on stderr (as --quiet). ``controller="auto"`` designs
    each of the three and keeps the best; ``b_range`` (``(lo, hi)`` or ``"auto"``) and
    ``mu_range`` search the controller's ``b`` and fractional order too (the result's ``space``
    holds the best design per controller)."""
    chosen = "auto" if controller == "auto" else _controller(controller)
    return Design(_document("tune", {"controller": chosen, "uncertain": _ranges(uncertain) or None,
                              "box_points": box_points, "k_range": k_range,
                              "omega_o_range": omega_o_range, "objective": objective,
                              "max_ms": max_ms, "min_phase_margin": min_phase_margin,
                              "min_delay_margin": min_delay_margin,
                              "min_gain_margin": min_gain_margin, "max_noise_gain": max_noise_gain,
                              "fs": fs, "t_end": t_end, "sampled_margin": sampled_margin,
                              "continuous": continuous, "grid": grid,
                              "max_effort": max_effort, "max_overshoot": max_overshoot,
                              "max_undershoot": max_undershoot, "u_max": u_max, "u_min": u_min,
                              "rate_max": rate_max, "at_omega_o": at_omega_o, "quiet": quiet,
                              "b_range": b_range, "mu_range": mu_range,
                              **_point(params, gains=False)}))


def robust(controller: str = "ifadrc", *,
           uncertain: Union[str, Sequence[str], Dict[str, Tuple[float, float]]],
           max_ms: Optional[float] = None, min_phase_margin: Optional[float] = None,
           min_delay_margin: Optional[float] = None,
           max_cells: Optional[int] = None, grow: bool = False,
           **params: Any) -> Robust:
    """Stability proven over a box of uncertain plant parameters (``foadrc robust``), or a
    certified-unstable point of it: ``uncertain`` holds ``NAME=LO:HI`` ranges (``a0``, ``b0``,
    ``delay``, the controller's ``b``, or a named plant parameter of ``plant`` given in
    ``params``), or a dict ``{"b0": (0.5, 2), ...}``; ``max_ms`` also proves ``|S| <= max_ms``
    and bounds Ms over the box; ``min_phase_margin`` (degrees) and ``min_delay_margin`` (s) prove
    the margins at every point of the box (``phase_margin``, ``delay_margin`` in the result); ``grow`` finds the largest proven scaling of the box. Returns the
    command's JSON document (``verdict``: ``"robustly stable"``, ``"not robustly stable"`` or
    ``"undecided"``)."""
    return Robust(_document("robust", {"controller": _controller(controller), "uncertain": _ranges(uncertain),
                                "max_ms": max_ms, "min_phase_margin": min_phase_margin,
                                "min_delay_margin": min_delay_margin,
                                "max_cells": max_cells, "grow": grow,
                                **_point(params)}))


def _named(name: str, value: Any, pairs: bool = False) -> Optional[str]:
    """``{"k": 1.0, ...}`` (or ``{"alpha": (0.1, 1.9)}`` with ``pairs``) as the CLI's
    ``k=1.0,...`` text."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise TypeError(f"invalid {name}: expected a dict of parameter values, got {type(value).__name__}")
    items = []
    for n, v in value.items():
        if not isinstance(n, str):
            raise TypeError(f"invalid {name}: names are strings, got {type(n).__name__}")
        if pairs:
            if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) != 2:
                raise TypeError(f"invalid {name}[{n!r}]: expected a (lo, hi) pair of numbers, got {v!r}")
            lo, hi = (_bound(f"{name}[{n!r}]", x) for x in v)
            items.append(f"{n}={lo}:{hi}")
        else:
            items.append(f"{n}={_bound(f'{name}[{n!r}]', v)}")
    return ",".join(items)


def _columns(where: str, **arrays: Any) -> List[Tuple[str, np.ndarray]]:
    out = []
    for name, value in arrays.items():
        if value is None:
            continue
        if isinstance(value, (str, bytes, bool, np.bool_)) or np.ndim(value) != 1:
            raise TypeError(f"invalid {where}{name}: expected a 1-D array of numbers")
        array = np.ascontiguousarray(value, dtype=np.float64)
        out.append((name, array))
    return out


def identify(t: Any = None, u: Any = None, y: Any = None, *, omega: Any = None,
             response: Any = None, logs: Optional[Sequence[Tuple[Any, Any, Any]]] = None,
             model: str = "ffopdt", delay: Union[str, float, None] = None,
             offset: str = "auto", init: Optional[Dict[str, float]] = None,
             fix: Optional[Dict[str, float]] = None,
             bounds: Optional[Dict[str, Tuple[float, float]]] = None,
             validate: Optional[Tuple[Any, Any, Any]] = None, starts: Optional[int] = None,
             seed: Optional[int] = None) -> Identified:
    """A fractional-order plant and its 95 % intervals from data (``foadrc identify``).

    Time data: arrays ``t, u, y`` (``u`` held between samples). Frequency data: ``omega`` and the
    complex ``response`` ``G(j omega)``. Several experiments on one plant: ``logs``, a list of
    ``(t, u, y)`` logs fitted jointly (one plant and delay, each log its own initial state and
    level ``offset_N``, each log's residuals weighted by its own noise; ``doc["logs"]`` and
    ``doc["consistency"]`` say how each log is fitted and whether one plant explains them all).
    ``model`` is a plant expression with named parameters
    (``"k/(T*s^alpha + 1)"``), a template (``"ffopdt"``, ``"two-term"``) or ``"auto"`` (four
    structures fitted and ranked by BIC: ``doc["structure"]``); ``delay`` is
    ``"auto"`` (fitted free and without, the smaller BIC kept: ``doc["delay_choice"]`` says
    which), ``"free"``, ``"none"`` or a fixed number of seconds (default: auto, for every model); ``offset``
    ``"auto"`` (the initial state chosen by the data: when ``u[0] != 0`` both are fitted and the
    better by AIC kept, ``initial_state`` says which), ``"free"`` (at rest at ``t[0]``) or
    ``"zero"`` (zero state); ``init``, ``fix``: ``{name: value}``;
    ``bounds``: ``{name: (lo, hi)}``; ``validate``: a second ``(t, u, y)`` log.

    Returns the command's JSON document: ``estimates`` (value, standard error, interval and its
    method per parameter), ``correlation``, ``warnings``, ``identifiable``, ``fit_percent``,
    ``whiteness``, ``validation_fit_percent`` (with ``validation_initial_state``, the
    validation log's own) and ``plant`` (``args``: the ``--plant``,
    ``--set``, ``--delay`` and ``--uncertain`` words; ``plant_kwargs(doc)`` gives them as the
    keyword arguments of ``robust`` and ``tune``)."""
    tables = []
    if logs is not None:
        if t is not None or u is not None or y is not None or omega is not None or response is not None:
            raise TypeError("identify: give logs (a joint fit) or t, u, y or omega, response, not both")
        if isinstance(logs, (str, bytes)) or not isinstance(logs, Sequence) or len(logs) < 2:
            raise TypeError("invalid logs: expected a list of two or more (t, u, y) tuples of arrays")
        for i, one in enumerate(logs):
            if not isinstance(one, (tuple, list)) or len(one) != 3:
                raise TypeError(f"invalid logs[{i}]: expected a (t, u, y) tuple of arrays")
            tables.append(_columns(f"logs[{i}] ", t=one[0], u=one[1], y=one[2]))
    elif omega is not None or response is not None:
        if t is not None or u is not None or y is not None:
            raise TypeError("identify: give t, u, y (time data) or omega, response (frequency data), not both")
        if omega is None or response is None:
            raise TypeError("identify: frequency data needs both omega and response")
        g = np.asarray(response)
        tables.append(_columns("", omega=omega, re=np.real(g), im=np.imag(g)))
    else:
        if t is None or u is None or y is None:
            raise TypeError("identify: time data needs t, u and y (or give omega and response, or logs)")
        tables.append(_columns("", t=t, u=u, y=y))
    other = None
    if validate is not None:
        if not isinstance(validate, (tuple, list)) or len(validate) != 3:
            raise TypeError("invalid validate: expected a (t, u, y) tuple of arrays")
        other = _columns("validate ", t=validate[0], u=validate[1], y=validate[2])
    if delay is not None and not isinstance(delay, str):
        delay = f"fixed:{_bound('delay', delay)}"
    if not isinstance(model, str):
        raise TypeError(f"invalid model: expected a plant expression or a template name, got {type(model).__name__}")
    words = _words("identify", {"model": model, "offset": offset,
                                "init": _named("init", init), "fix": _named("fix", fix),
                                "bounds": _named("bounds", bounds, pairs=True),
                                "starts": starts, "seed": seed})[1:]
    if delay is not None:
        words.append(f"--delay={delay}")
    words.append("--format=json")
    try:
        out = _foadrc.identify(tables, other, words)
    except ValueError as e:
        message = str(e)
        if "Usage:" in message or "try '--help'" in message:
            raise ValueError(_pythonic(message)) from None
        raise
    return Identified(json.loads(out))


def plant_kwargs(identified: Dict[str, Any]) -> Dict[str, Any]:
    """An ``identify`` document's plant as keyword arguments of ``robust`` and ``tune``:
    ``plant``, ``params``, ``delay`` and ``uncertain``."""
    flags = identified["plant"]
    params = {}
    for item in flags["set"]:
        name, value = item.split("=", 1)
        params[name] = float(value)
    out: Dict[str, Any] = {"plant": flags["plant"], "params": params, "uncertain": list(flags["uncertain"])}
    if flags.get("delay") is not None:
        out["delay"] = float(flags["delay"])
    return out


def report(out: str = "reports", *, analysis: Optional[str] = None, map_points: Optional[int] = None,
           boundary_samples: Optional[int] = None, quiet: bool = False) -> str:
    """The main job (``foadrc report``): the paper reproduced and audited as a Markdown report
    with figures and datasets in ``out``; returns the command's summary text."""
    return _output("report", {"out": out, "analysis": analysis, "map_points": map_points,
                              "boundary_samples": boundary_samples, "quiet": quiet}, fmt="")


def _values(name: str, value: Any) -> np.ndarray:
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise TypeError(f"invalid {name}: expected a number or a 1-D array of numbers, got {type(value).__name__}")
    array = np.asarray(value)
    if array.dtype == object or array.dtype.kind not in "iuf":
        raise TypeError(f"invalid {name}: expected real numbers, got an array of dtype {array.dtype}")
    if array.ndim > 1:
        raise ValueError(f"invalid {name}: expected a scalar or a 1-D array, got shape {array.shape}")
    if array.ndim == 1 and array.size == 0:
        raise ValueError(f"invalid {name}: empty array (expected at least one value)")
    return array.astype(np.float64, order="C", copy=False)


def _table(columns: Dict[str, Any]) -> Table:
    out = Table()
    for name, column in columns.items():
        if isinstance(column, tuple):
            codes, categories = column
            labels = np.array(categories if categories else [""], dtype=object)
            out[name] = labels[codes]
        else:
            out[name] = column
    return out


def _evaluate(controller: Any, threads: Optional[int], outputs: Optional[Sequence[str]],
              params: Dict[str, Any], outer: bool, uncertain: Any = None,
              named: Optional[Dict[str, Any]] = None) -> Table:
    for name in ("beta1", "beta2"):
        if name in params:
            raise ValueError(f"invalid {name}: sweeps use the bandwidth form beta1 = 2 omega_o, "
                             "beta2 = omega_o^2; give omega_o")
    unknown = set(params) - set(_SWEEPABLE) - {"q_max", "plant"}
    if unknown:
        raise TypeError(f"unknown parameter(s) {sorted(unknown)}; expected some of "
                        f"{sorted(_SWEEPABLE) + ['plant', 'q_max']}")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, numbers.Integral)
                                or threads < 1):
        raise ValueError(f"invalid threads = {threads!r}: expected a positive integer or None (all cores)")
    base = dict(_BASE)
    for name in ("q_max", "plant"):
        if name in params:
            base[name] = params.pop(name)
    if base["plant"] is not None and not isinstance(base["plant"], str):
        raise TypeError("invalid plant: expected an expression such as '1/(s^0.9 + 10)'")
    if isinstance(base["q_max"], bool) or not isinstance(base["q_max"], numbers.Integral):
        raise TypeError("invalid q_max: expected an integer")
    if not 1 <= int(base["q_max"]) <= 2**32 - 1:
        raise ValueError(f"invalid q_max = {base['q_max']}: expected 1 <= q_max <= 4294967295")
    if isinstance(controller, str):
        controllers = [controller]
    else:
        controllers = [_controller(c) for c in np.asarray(controller, dtype=object).ravel()]
    if named is not None and not isinstance(named, dict):
        raise TypeError(f"invalid params: expected a dict of plant parameter values, got {type(named).__name__}")
    plant_params: Dict[str, float] = {}
    # Each array under the engine's name of its parameter: a loop parameter's (k is K) or a named
    # plant parameter's own. The two namespaces never mix: a plant parameter named k is not the
    # controller gain k (K), whatever the order of the arguments.
    arrays: List[Tuple[str, np.ndarray]] = []
    for name, value in (named or {}).items():
        if not isinstance(name, str):
            raise TypeError(f"invalid params: names are strings, got {type(name).__name__}")
        if name in _RESERVED:
            raise ValueError(f"invalid params[{name!r}]: {name} is a parameter of the loop, not a named "
                             "parameter of the plant; give it as a keyword")
        values = _values(f"params[{name!r}]", value)
        # The base needs a value of every named parameter; an array's first stands in.
        plant_params[name] = float(np.atleast_1d(values)[0])
        if values.ndim == 1 or outer:
            arrays.append((name, np.atleast_1d(values)))
    for name, value in params.items():
        values = _values(name, value)
        if values.ndim == 0 and not outer:
            base[name] = float(values)
        else:
            arrays.append((_SWEEPABLE[name], np.atleast_1d(values)))
    if outer and arrays:
        mesh = np.meshgrid(*[a for _, a in arrays], indexing="ij")
        arrays = [(name, np.ascontiguousarray(m.ravel())) for (name, _), m in zip(arrays, mesh)]
        if len(controllers) > 1:
            # Controllers slowest of all, as in `foadrc sweep --controllers`.
            n = arrays[0][1].shape[0]
            arrays = [(name, np.tile(a, len(controllers))) for name, a in arrays]
            controllers = [c for c in controllers for _ in range(n)]
    elif arrays:
        lengths = {name: a.shape[0] for name, a in arrays}
        n = max(lengths.values())
        if len(controllers) > 1:
            n = max(n, len(controllers))
        if any(length not in (1, n) for length in lengths.values()):
            raise ValueError(f"invalid parameters: arrays of lengths {lengths} do not broadcast "
                             "(element-wise: every array of one length, or length 1)")
        arrays = [(name, np.ascontiguousarray(np.broadcast_to(a, (n,)))) for name, a in arrays]
    if len(controllers) > 1 and arrays and len(controllers) != arrays[0][1].shape[0]:
        raise ValueError(f"invalid controller: {len(controllers)} controllers for "
                         f"{arrays[0][1].shape[0]} points (one, or one per point)")
    chosen = list(outputs) if outputs is not None else list(DEFAULT_OUTPUTS)
    b = base["b"]
    ranges = _ranges(uncertain)
    if ranges and outputs is None:
        chosen.append("robust")
    columns = _foadrc.evaluate(
        controllers, arrays, chosen, threads,
        float(base["mu"]), float(base["a0"]), float(base["b0"]), None if b is None else float(b),
        float(base["k"]), float(base["omega_o"]), int(base["q_max"]), base["plant"],
        float(base["delay"]), plant_params, ranges)
    return _table(columns)


def sweep(controller: Union[str, Sequence[str]] = "ifadrc", *, threads: Optional[int] = None,
          outputs: Optional[Sequence[str]] = None,
          uncertain: Union[str, Sequence[str], Dict[str, Tuple[float, float]], None] = None,
          params: Optional[Dict[str, ArrayLike]] = None,
          **kwargs: ArrayLike) -> Table:
    """Verdicts at many points, element-wise: each of ``mu, a0, b0, b, k, omega_o, delay`` a
    scalar or a 1-D array, and so each named parameter of ``plant`` in ``params`` (a dict),
    arrays broadcast together (not an outer product; see ``grid``); ``plant`` and ``q_max``
    fixed. Computed in parallel on ``threads`` threads (``None``: all cores) with the GIL
    released, by the certified sparse root finder of ``foadrc sweep``. With ``uncertain``
    (``NAME=LO:HI`` texts or ``{"b0": (0.5, 2)}``) the column ``robust`` holds every point's
    verdict over that box, proven as ``foadrc robust`` proves it.

    Returns ``{column: numpy array}`` with the columns of ``foadrc sweep``: ``index``,
    ``controller``, the array parameters (``K`` for ``k``), ``p``, ``q`` and ``outputs``
    (default ``DEFAULT_OUTPUTS``; ``OUTPUTS`` lists all): floats with NaN where a row has no
    value, counts as int64, ``certified`` as bool, ``verdict`` as strings (``"error"`` where a
    point was rejected), as a ``Table`` (a dict of those arrays): ``.to_pandas()`` and
    ``.to_polars()`` make a DataFrame of it (text columns as categoricals), and a notebook
    shows it as a table with the verdicts coloured.

    >>> r = sweep("ifadrc", k=[50.0, 150.0, 450.0], omega_o=400.0)
    >>> list(r["verdict"]), r["margin"].dtype
    (['stable', 'stable', 'stable'], dtype('float64'))
    >>> list(sweep("ifadrc", omega_o=[20.0, 400.0], uncertain={"b0": (0.5, 2), "a0": (-20, 20)})["robust"])
    ['not robustly stable', 'robustly stable']
    """
    return _evaluate(controller, threads, outputs, dict(kwargs), outer=False,
                     uncertain=uncertain, named=params)


def grid(controller: Union[str, Sequence[str]] = "ifadrc", *, threads: Optional[int] = None,
         outputs: Optional[Sequence[str]] = None,
         uncertain: Union[str, Sequence[str], Dict[str, Tuple[float, float]], None] = None,
         params: Optional[Dict[str, ArrayLike]] = None, fs: Optional[float] = None,
         **kwargs: ArrayLike) -> Table:
    """Like ``sweep`` but over the outer product of the array parameters, in the order given
    (the first slowest; the named parameters of ``params`` first), row for row the table of
    ``foadrc sweep`` with one ``--axis`` per array parameter in that order.

    With ``fs`` (Hz) the verdicts and margins are the certified sampled loop's at that rate
    (``sampled_stability(..., as_simulated=True)`` at every point, on ``threads`` threads): the
    columns are the array parameters and ``verdict``, ``certified``, ``unstable_count``, ``ms``,
    ``phase_margin_deg``, ``gain_margin_db``, ``delay_margin`` (NaN where a figure is undefined,
    e.g. the delay margin of an unstable loop); ``outputs`` and ``uncertain`` are not taken.

    >>> g = grid("ifadrc", k=[50.0, 150.0], omega_o=[100.0, 400.0, 1600.0])
    >>> len(g["verdict"]), g["K"][:3].tolist()
    (6, [50.0, 50.0, 50.0])
    >>> s = grid("ifadrc", k=[1000.0], omega_o=[320.043, 402.91], fs=8000)
    >>> [round(float(m), 3) for m in s["ms"]]
    [1.599, 1.908]
    """
    if fs is not None:
        if outputs is not None or uncertain is not None:
            raise ValueError("invalid fs: a sampled grid has its own columns (no outputs, no uncertain)")
        return _sampled_grid(controller, threads, dict(kwargs), params or {}, fs)
    return _evaluate(controller, threads, outputs, dict(kwargs), outer=True,
                     uncertain=uncertain, named=params)


_SAMPLED_COLUMNS = ("ms", "phase_margin_deg", "gain_margin_db", "delay_margin")


def _sampled_grid(controller: Any, threads: Optional[int], kwargs: Dict[str, Any],
                  named: Dict[str, Any], fs: float) -> Table:
    """``grid(..., fs=)``: the certified sampled verdict at every point of the outer product
    (the named parameters' axes first, then the others in the order given)."""
    from concurrent.futures import ThreadPoolExecutor
    import itertools
    import os

    controller = _controller(controller)
    # (is a plant parameter, name, values): a plant parameter named k and the controller gain k
    # (K) are two axes, never one.
    axes = [(True, n, np.asarray(v, dtype=float)) for n, v in named.items() if np.ndim(v) > 0]
    axes += [(False, n, np.asarray(v, dtype=float)) for n, v in kwargs.items()
             if n in _SWEEPABLE and np.ndim(v) > 0]
    for in_plant, n, a in axes:
        if a.ndim != 1:
            label = f"params[{n!r}]" if in_plant else n
            raise ValueError(f"invalid {label}: expected a scalar or a 1-D array")
    fixed = {n: v for n, v in kwargs.items() if not (n in _SWEEPABLE and np.ndim(v) > 0)}
    fixed_named = {n: v for n, v in named.items() if np.ndim(v) == 0}
    points = list(itertools.product(*[a.tolist() for _, _, a in axes]))

    def one(values: Tuple[float, ...]) -> Dict[str, Any]:
        point = dict(fixed)
        plant_values = dict(fixed_named)
        for (in_plant, n, _), v in zip(axes, values):
            if in_plant:
                plant_values[n] = v
            else:
                point[n] = v
        if plant_values:
            point["params"] = plant_values
        return sampled_stability(controller, fs=fs, as_simulated=True, **point)

    with ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1) as pool:
        docs = list(pool.map(one, points))
    out = Table()
    for i, (in_plant, n, _) in enumerate(axes):
        out[n if in_plant else _SWEEPABLE[n]] = np.array([p[i] for p in points], dtype=float)
    out["verdict"] = np.array([d["verdict"] for d in docs])
    out["certified"] = np.array([bool(d["certified"]) for d in docs])
    out["unstable_count"] = np.array([math.nan if d["unstable_count"] is None
                                      else d["unstable_count"] for d in docs], dtype=float)
    for c in _SAMPLED_COLUMNS:
        out[c] = np.array([math.nan if d[c] is None else d[c] for d in docs], dtype=float)
    return out
