"""Results as objects: each a ``dict`` of the command's document (numpy arrays where the CLI has
lists, so scripts written for the functions keep working), with attribute access, ``to_dict()``
(the CLI's JSON document itself), a readable ``repr``, and ``plot()`` (matplotlib, optional)."""

import copy
import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _plot


class Result(Dict[str, Any]):
    """A command's document: ``result["key"]`` or ``result.key``; ``to_dict()`` is the CLI's JSON
    document (plain lists and numbers)."""

    _arrays: Tuple[str, ...] = ()

    def __init__(self, doc: Dict[str, Any]):
        raw = dict(doc)  # the lists stay the document's: the arrays are copies
        super().__init__(doc)
        for name in self._arrays:
            if name in self and isinstance(self[name], list):
                self[name] = np.array(self[name], dtype=np.float64)
        self._raw = raw

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no {name!r}; its keys are {list(self)}") from None

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's JSON document (a copy)."""
        return copy.deepcopy(self._raw)

    def _summary(self) -> str:
        return ", ".join(f"{k}={self[k]!r}" for k in ("verdict",) if k in self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._summary()})"


def _number(v: Any, unit: str = "") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.4g}{unit}"


class Response(Result):
    """A step response (``simulate``): ``t``, ``y``, ``u`` (the applied input), ``z1``, ``z2``,
    ``q_hat``, ``f_true``, ``metrics``, ``limits`` when the actuator is limited.
    ``plot()`` draws ``y`` and ``u`` with the actuator's limits shaded."""

    _arrays = ("t", "y", "u", "z1", "z2", "q_hat", "f_true", "y_continuous", "u_computed",
               "u_continuous", "load")

    def _summary(self) -> str:
        m = self.get("metrics") or {}
        return (f"{len(self['t'])} samples, settling {_number(m.get('settling_time'), ' s')}, "
                f"overshoot {_number(m.get('overshoot_percent'), ' %')}")

    def plot(self, ax: Optional[Sequence[Any]] = None) -> Any:
        """``y`` over ``t`` (with the reference) and ``u`` (the limits shaded) on two axes
        (``ax``: a pair, or ``None`` for a new figure); returns the two axes."""
        return _plot.response(self, ax)


class Bode(Result):
    """A frequency response (``bode``): ``omega`` (rad/s), ``magnitude_db``, ``phase_deg``
    (and ``re``, ``im`` for the sampled loop). ``plot()`` draws magnitude and phase."""

    _arrays = ("omega", "magnitude_db", "phase_deg", "re", "im")

    def _summary(self) -> str:
        w = self["omega"]
        return f"{len(w)} frequencies, {w[0]:.3g} to {w[-1]:.3g} rad/s"

    def plot(self, ax: Optional[Sequence[Any]] = None, label: Optional[str] = None) -> Any:
        """Magnitude (dB) and phase (degrees) over ``omega`` (log axis) on two axes (``ax``: a
        pair, or ``None``); returns the two axes."""
        return _plot.bode(self, ax, label)


class Nyquist(Result):
    """The loop gain ``L(j omega)`` on a frequency grid: ``omega``, ``re``, ``im``, and the
    loop's ``ms`` (from ``margins``). ``plot()`` draws it with the unit circle, the critical
    point and the circle ``|1 + L| = 1/Ms`` it touches."""

    _arrays = ("omega", "re", "im")

    def _summary(self) -> str:
        return f"{len(self['omega'])} frequencies, Ms {_number(self.get('ms'))}"

    def plot(self, ax: Optional[Any] = None) -> Any:
        """The Nyquist curve (and its mirror for negative frequencies); returns the axes."""
        return _plot.nyquist(self, ax)


class Margins(Result):
    """Gain, phase and delay margins, Ms, Mt, bandwidth and noise gain (``margins``)."""

    def _summary(self) -> str:
        return (f"verdict={self.get('verdict')!r}, gm={_number(self.get('gain_margin_db'), ' dB')}, "
                f"pm={_number(self.get('phase_margin_deg'), ' deg')}, "
                f"dm={_number(self.get('delay_margin'), ' s')}, ms={_number(self.get('ms'))}")


class Robust(Result):
    """A verdict over a box of plant parameters (``robust``): ``verdict``, ``counterexample``,
    ``cells``, ``ms``, ``notes``."""


class Design(Result):
    """A design (``tune``): ``K``, ``omega_o``, the constraints' worst values and slacks,
    ``active``; ``loop()`` is the designed loop (a ``Loop``)."""

    def _summary(self) -> str:
        return (f"controller={self.get('controller')!r}, K={_number(self.get('K'))}, "
                f"omega_o={_number(self.get('omega_o'))}, active={self.get('active')!r}")


class Identified(Result):
    """A plant identified from data (``identify``): ``estimates``, ``correlation``,
    ``warnings``, ``identifiable``, ``fit_percent``, ... as the CLI's document; ``plant`` is the
    identified ``Plant`` (its rounded values, as the flags carry them) and ``uncertain`` its 95 %
    box ``{name: (lo, hi)}``, ready for ``Loop(plant=fit.plant).robust(fit.uncertain)``."""

    def _summary(self) -> str:
        return (f"model={self.get('model')!r}, fit={_number(self.get('fit_percent'), ' %')}, "
                f"identifiable={self.get('identifiable')!r}")

    @property
    def plant(self) -> Any:
        """The identified plant (a ``Plant``)."""
        from ._loop import plant_of

        return plant_of(self)[0]

    @property
    def uncertain(self) -> Dict[str, Tuple[float, float]]:
        """The identified 95 % box, ``{name: (lo, hi)}`` (empty when it is too wide to design on)."""
        from ._loop import plant_of

        return plant_of(self)[1]
