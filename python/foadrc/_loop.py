"""``Plant`` and ``Loop``: the objects a design script holds, with methods that read like the
domain (``loop.stability()``, ``loop.margins(fs=8000)``, ``loop.step().plot()``); each method is
the package's function of the same meaning on the loop's parameters, and returns its result as
an object (a ``dict`` of the document, ``to_dict()`` the CLI's JSON, ``plot()`` where a figure
means something)."""

import dataclasses
import math
import numbers
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np

from . import _api
from ._results import Bode, Design, Margins, Nyquist, Response, Result, Robust  # noqa: F401


def _real(name: str, value: Any, positive: bool = False) -> Optional[float]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"invalid {name}: expected a number, got {type(value).__name__}")
    number = float(value)
    if not math.isfinite(number) or (positive and number <= 0):
        raise ValueError(f"invalid {name} = {number}: expected a finite number{' > 0' if positive else ''}")
    return number


@dataclasses.dataclass(frozen=True)
class Plant:
    """A plant: the paper's ``b0/(s^mu + a0)`` (``expression=None``; ``a0``, ``b0``, its order the
    loop's ``mu``), or an expression of your own with named parameters (``params``), each with
    an input ``delay`` (s).

    >>> Plant("k/(T*s^alpha + 1)", params={"k": 2.5, "T": 120, "alpha": 1.2}, delay=0.9)
    Plant('k/(T*s^alpha + 1)', params={'k': 2.5, 'T': 120, 'alpha': 1.2}, delay=0.9)
    """

    expression: Optional[str] = None
    params: Mapping[str, float] = dataclasses.field(default_factory=dict)
    delay: float = 0.0
    a0: Optional[float] = None
    b0: Optional[float] = None

    def __post_init__(self) -> None:
        if self.expression is not None and not isinstance(self.expression, str):
            raise TypeError(f"invalid expression: expected a plant expression, got {type(self.expression).__name__}")
        if not isinstance(self.params, Mapping):
            raise TypeError("invalid params: expected a dict of the expression's named parameters")
        for name, value in self.params.items():
            _real(f"params[{name!r}]", value)
        if self.params and self.expression is None:
            raise ValueError("invalid params: the paper's plant has a0 and b0, not named parameters (give an expression)")
        if self.expression is not None and (self.a0 is not None or self.b0 is not None):
            raise ValueError("invalid a0/b0: they are the paper's plant's; write them into the expression")
        _real("delay", self.delay)
        _real("a0", self.a0)
        _real("b0", self.b0)

    def kwargs(self) -> Dict[str, Any]:
        """The plant as keyword arguments of the package's functions."""
        out: Dict[str, Any] = {}
        if self.expression is not None:
            out["plant"] = self.expression
            if self.params:
                out["params"] = dict(self.params)
        for name in ("a0", "b0"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        if self.delay:
            out["delay"] = self.delay
        return out

    def __repr__(self) -> str:
        parts = [repr(self.expression)] if self.expression is not None else []
        parts += [f"params={dict(self.params)!r}"] if self.params else []
        parts += [f"{n}={getattr(self, n)!r}" for n in ("a0", "b0") if getattr(self, n) is not None]
        parts += [f"delay={self.delay!r}"] if self.delay else []
        return f"Plant({', '.join(parts)})"


@dataclasses.dataclass(frozen=True)
class Loop:
    """A controller on a plant: ``controller`` (``"iadrc"``, ``"fadrc"``, ``"ifadrc"``), the
    observer's order ``mu`` (the paper's plant's order too), the gain estimate ``b``, ``K``,
    ``omega_o``, the sampling rate ``fs`` (Hz) the sampled methods default to, and the
    actuator's limits ``u_max``, ``u_min``, ``rate_max`` (applied in ``step`` and ``export``).
    ``None`` is the paper's value (``b``: the plant's high-frequency gain).

    >>> loop = Loop("ifadrc", mu=0.8, K=150, omega_o=400)
    >>> loop.stability().verdict
    'stable'
    >>> round(loop.margins().phase_margin_deg, 1)
    122.4
    """

    controller: str = "ifadrc"
    plant: Plant = dataclasses.field(default_factory=Plant)
    mu: Union[float, str, None] = None
    b: Optional[float] = None
    K: Optional[float] = None
    omega_o: Optional[float] = None
    fs: Optional[float] = None
    u_max: Optional[float] = None
    u_min: Optional[float] = None
    rate_max: Optional[float] = None
    q_max: Optional[int] = None

    def __post_init__(self) -> None:
        if not isinstance(self.plant, Plant):
            raise TypeError(f"invalid plant: expected a foadrc.Plant, got {type(self.plant).__name__}")
        _api._controller(self.controller)
        for name in ("b", "K", "omega_o", "u_max", "u_min", "rate_max"):
            _real(name, getattr(self, name))
        _real("fs", self.fs, positive=True)

    def kwargs(self) -> Dict[str, Any]:
        """The loop's point as keyword arguments of the package's functions."""
        out = self.plant.kwargs()
        for name, key in (("mu", "mu"), ("b", "b"), ("K", "k"), ("omega_o", "omega_o"),
                          ("q_max", "q_max")):
            if getattr(self, name) is not None:
                out[key] = getattr(self, name)
        return out

    def _limits(self) -> Dict[str, Any]:
        return {n: getattr(self, n) for n in ("u_max", "u_min", "rate_max") if getattr(self, n) is not None}

    def _fs(self, fs: Optional[float]) -> Optional[float]:
        return self.fs if fs is None else fs

    def replace(self, **changes: Any) -> "Loop":
        """A copy with ``changes`` (``loop.replace(K=200)``)."""
        copy: Loop = dataclasses.replace(self, **changes)
        return copy

    def stability(self, method: Optional[str] = None) -> Any:
        """The certified continuous verdict (``foadrc stability``): a ``Stability``."""
        return _api.stability(self.controller, method=method, **self.kwargs())

    def sampled_stability(self, fs: Optional[float] = None, **options: Any) -> Result:
        """The certified verdict of the sampled loop at ``fs`` (default the loop's), as
        ``foadrc stability --fs`` (``options``: ``method``, ``order``, ``as_simulated``, ...)."""
        rate = self._fs(fs)
        if rate is None:
            raise ValueError("invalid fs: the sampled loop needs a rate (give fs, or Loop(fs=...))")
        return _api.sampled_stability(self.controller, fs=rate, **options, **self.kwargs())

    def margins(self, fs: Optional[float] = None, hold: bool = False) -> Margins:
        """Gain, phase and delay margins, Ms, Mt, bandwidth (``foadrc margins``)."""
        return _api.margins(self.controller, fs=fs, hold=hold, **self.kwargs())

    def bode(self, object: str = "compensated", omega: Any = None, fs: Optional[float] = None) -> Bode:
        """A frequency response (``foadrc bode``): ``object`` ``"compensated"``, ``"plant"``,
        ``"closed-loop"``, ``"disturbance"``, ``"controller"``, ...; with ``fs`` the sampled
        ``"loop"`` or ``"plant"``."""
        return _api.bode(self.controller, object, omega=omega, fs=fs, **self.kwargs())

    def nyquist(self, omega: Any = None, fs: Optional[float] = None) -> Nyquist:
        """The loop gain broken at the plant input, ``L = G H`` (continuous: the plant's and the
        feedback law's responses, ``arg L = arg G + arg(-H) + 180``; with ``fs`` the sampled
        loop's own), with the loop's ``ms``."""
        rate = fs
        if rate is not None:
            b = self.bode("loop", omega=omega, fs=rate)
            re, im = b["re"], b["im"]
        else:
            g = self.bode("plant", omega=omega)
            h = self.bode("controller", omega=g["omega"])
            magnitude = 10.0 ** ((g["magnitude_db"] + h["magnitude_db"]) / 20.0)
            phase = np.radians(g["phase_deg"] + h["phase_deg"] + 180.0)
            b = g
            re, im = magnitude * np.cos(phase), magnitude * np.sin(phase)
        ms = self.margins().get("ms") if rate is None else self.sampled_stability(
            rate, as_simulated=True).get("ms")
        return Nyquist({"omega": b["omega"].tolist(), "re": np.asarray(re).tolist(),
                        "im": np.asarray(im).tolist(), "ms": ms, "fs": rate})

    def step(self, t_end: Optional[float] = None, fs: Optional[float] = None, **options: Any) -> Response:
        """The step response of the sampled loop (``foadrc simulate``) with the loop's actuator
        limits; ``continuous=True`` for the continuous loop."""
        return _api.simulate(self.controller, t_end=t_end, fs=self._fs(fs),
                             **{**self._limits(), **options}, **self.kwargs())

    def robust(self, uncertain: Any, **options: Any) -> Robust:
        """Stability (and ``max_ms``, margins) proven over a box of plant parameters
        (``foadrc robust``): ``uncertain={"b0": (0.5, 2)}``."""
        return _api.robust(self.controller, uncertain=uncertain, **options, **self.kwargs())

    def tune(self, **options: Any) -> Design:
        """A design for the loop's plant (``foadrc tune``; ``fs`` defaults to the loop's); the
        result's ``loop()`` is the designed loop."""
        options.setdefault("fs", self.fs)
        point = {k: v for k, v in self.kwargs().items() if k not in ("k", "omega_o")}
        design = _api.tune(self.controller, **{**self._limits(), **options}, **point)
        params = design.get("params", {})
        designed = self.replace(controller=design.get("controller", self.controller),
                                K=design.get("K"), omega_o=design.get("omega_o"),
                                b=params.get("b", self.b), mu=params.get("mu", self.mu))
        setattr(design, "_loop", designed)
        return design

    def export(self, out: str = "controller", **options: Any) -> Dict[str, Any]:
        """The discrete controller for a target written into ``out`` (``foadrc export``), with
        the loop's rate and actuator limits."""
        return _api.export(self.controller, out, fs=self._fs(options.pop("fs", None)),
                           **{**self._limits(), **options}, **self.kwargs())


def _design_loop(self: Design) -> Loop:
    """The designed loop."""
    loop = getattr(self, "_loop", None)
    if not isinstance(loop, Loop):
        raise ValueError("this design was not made by Loop.tune: build Loop(...) from its K and omega_o")
    return loop


Design.loop = _design_loop  # type: ignore[attr-defined]


def plant_of(identified: Mapping[str, Any]) -> Tuple[Plant, Dict[str, Tuple[float, float]]]:
    """An ``identify`` document's plant (a ``Plant``) and its 95 % box (``{name: (lo, hi)}``)."""
    kwargs = _api.plant_kwargs(dict(identified))
    plant = Plant(kwargs["plant"], params=kwargs.get("params", {}), delay=kwargs.get("delay", 0.0) or 0.0)
    box: Dict[str, Tuple[float, float]] = {}
    for item in identified["plant"]["uncertain"]:
        name, span = item.split("=", 1)
        lo, hi = span.split(":")
        box[name] = (float(lo), float(hi))
    return plant, box
