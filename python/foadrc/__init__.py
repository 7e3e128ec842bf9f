"""foadrc: stability and frequency analysis of fractional-order ADRC, from Python.

The Rust library underneath is the one the ``foadrc`` command line runs. Every function takes the
command's flags as keyword arguments (``mu, a0, b0, b, k, omega_o, beta1, beta2, q_max, plant,
delay``, and ``params={"k": 2.5, ...}`` for the named parameters of ``plant``), each optional with the paper's defaults (Li & Zhu, Section V: ``mu = 0.8, a0 = 10,
b0 = b = 1, K = 150, omega_o = 400``), and returns the numbers the CLI's ``--format json``
prints, with arrays as numpy arrays. ``sweep`` and ``grid`` evaluate many points in parallel
with the GIL released.

A parameter not given is the paper's value, also with a ``plant`` of your own: ``k=None`` is
``K = 150`` and ``omega_o=None`` is ``400`` (a ``UserWarning`` says so when a ``plant`` is given
without them; ``tune`` chooses them). The controller's ``b`` defaults to the plant's
high-frequency gain, and the horizon of a user plant's step to one derived from the loop; the
documents' ``notes`` say which values were defaulted and from what.

Numbers are Python (or numpy) numbers; a string is never read as a number, except where the
text is the value: ``mu`` as an exact fraction (``"4/5"``), ``"none"`` to lift one of ``tune``'s
limits, and the CLI's range texts (``"b0=0.5:2"``). Ranges are ``(lo, hi)`` pairs
(``k_range=(0.001, 0.2)``, ``band=(1e-2, 1e5)``, ``uncertain={"b0": (2, 3)}``).

Errors: a value out of its range is a ``ValueError`` with the library's message (naming the
parameter and the accepted range, never the command line's usage text); a value of the wrong
type is a ``TypeError`` naming the parameter.

>>> import foadrc
>>> foadrc.stability("ifadrc").verdict
'stable'
"""

from ._api import (  # noqa: F401 (the package's public names)
    bode,
    boundary,
    CONTROLLERS,
    DEFAULT_OUTPUTS,
    derive,
    export,
    grid,
    identify,
    margins,
    mse,
    OUTPUTS,
    plant_kwargs,
    report,
    robust,
    sampled_stability,
    simulate,
    stability,
    Stability,
    sweep,
    tune,
    __version__,
)
from ._loop import Loop, Plant  # noqa: F401
from ._table import Table  # noqa: F401
from ._results import Bode, Design, Identified, Margins, Nyquist, Response, Robust  # noqa: F401

__all__ = [
    "Bode",
    "Design",
    "Identified",
    "Loop",
    "Margins",
    "Nyquist",
    "Plant",
    "Response",
    "Robust",
    "bode",
    "boundary",
    "CONTROLLERS",
    "DEFAULT_OUTPUTS",
    "derive",
    "export",
    "grid",
    "identify",
    "margins",
    "mse",
    "OUTPUTS",
    "plant_kwargs",
    "report",
    "robust",
    "sampled_stability",
    "simulate",
    "stability",
    "Stability",
    "sweep",
    "Table",
    "tune",
]

for _name in __all__:
    _public = globals()[_name]
    if hasattr(_public, "__module__") and getattr(_public, "__module__", None) in ("foadrc._api", "foadrc._table", "foadrc._loop", "foadrc._results"):
        _public.__module__ = "foadrc"
del _name, _public
