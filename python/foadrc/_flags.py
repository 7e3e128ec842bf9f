"""The keyword arguments of the package's functions as the command line's words, and the
command's answer (its JSON document) or its error in Python's terms: the one place where flag
spelling lives."""

from __future__ import annotations

import json
import numbers
import re
import warnings
from typing import cast, Any, Dict, List

import numpy as np

from . import _foadrc

# The point's flags, in the CLI's order.
_POINT = ("mu", "a0", "b0", "b", "k", "omega_o", "beta1", "beta2", "q_max", "plant", "delay",
          "params")
# The paper's values (the CLI's defaults), for the sweep's fixed values.
_BASE = {"mu": 0.8, "a0": 10.0, "b0": 1.0, "b": None, "k": 150.0, "omega_o": 400.0,
         "q_max": 100, "plant": None, "delay": 0.0}
# Parameters a sweep can vary (the sweep engine's names).
_SWEEPABLE = {"mu": "mu", "a0": "a0", "b0": "b0", "b": "b", "k": "K", "omega_o": "omega_o",
              "delay": "delay"}


# Names a plant parameter cannot have (foadrc::model::plant::RESERVED; Python's k is K).
_RESERVED = {"s", "mu", "a0", "b0", "b", "K", "beta1", "beta2", "omega_o", "delay"}

# Flags without a value, and flags given once per item of a list.
_SWITCHES = {"continuous", "as_simulated", "grow", "hold", "quiet"}
_REPEATED = {"uncertain"}
# Flags that take a number (a string there is a type error; "none" lifts a tune limit).
_NUMERIC = {"a0", "b0", "b", "k", "omega_o", "beta1", "beta2", "q_max", "delay", "fs", "t_end",
            "order", "memory", "samples", "grid", "box_points", "from", "to", "sampled_margin", "band",
            "map_points", "boundary_samples", "max_ms", "min_phase_margin", "min_delay_margin",
            "min_gain_margin", "at_omega_o", "max_noise_gain", "max_cells", "u_max", "u_min", "rate_max", "max_effort",
            "max_overshoot", "max_undershoot", "reference", "starts", "seed"}


def _text(name: str, value: Any) -> str:
    """One flag value as the CLI reads it (floats in shortest round-trip form)."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"invalid {name}: expected a number, got a bool")
    if isinstance(value, str):
        if name not in _NUMERIC or value == "none":
            return value
        raise TypeError(f"invalid {name}: expected a number, got the string {value!r}")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    raise TypeError(f"invalid {name}: expected a number, got {type(value).__name__}")


# Flags that take a range: a (lo, hi) pair, written LO:HI.
_PAIRS = {"k_range", "omega_o_range", "band", "b_range", "mu_range"}


def _pair(name: str, value: Any) -> str:
    """A range as the CLI reads it: a ``(lo, hi)`` pair of numbers (or the CLI's ``"lo:hi"``)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bytes, dict)) or not hasattr(value, "__len__") or len(value) != 2:
        raise TypeError(f"invalid {name}: expected a (lo, hi) pair of numbers, got {value!r}")
    lo, hi = (_bound(name, v) for v in value)
    return f"{lo}:{hi}"


def _flag(name: str) -> str:
    return "--" + name.rstrip("_").replace("_", "-")


def _words(command: str, options: Dict[str, Any]) -> List[str]:
    words = [command]
    for name, value in options.items():
        if value is None or (value is False and name in _SWITCHES):
            continue
        if value is True and name in _SWITCHES:
            words.append(_flag(name))
        elif name == "params":
            # The plant's named parameters: one --set NAME=VALUE each.
            if not isinstance(value, dict):
                raise TypeError(f"invalid params: expected a dict of plant parameter values, got {type(value).__name__}")
            for n, v in value.items():
                if not isinstance(n, str):
                    raise TypeError(f"invalid params: names are strings, got {type(n).__name__}")
                if isinstance(v, str):
                    raise TypeError(f"invalid params[{n!r}]: expected a number, got the string {v!r}")
                words.append(f"--set={n}={_text(n, v)}")
        elif isinstance(value, (list, tuple)) and name in _REPEATED:
            for v in value:
                words.append(f"{_flag(name)}={_text(name, v)}")
        elif name in _PAIRS:
            words.append(f"{_flag(name)}={_pair(name, value)}")
        else:
            words.append(f"{_flag(name)}={_text(name, value)}")
    return words


def _pythonic(message: str) -> str:
    """A command-line parser's message in Python's terms: no usage text, flags as parameters."""
    text = message.split("\n\nUsage:")[0].split("\n\nFor more information")[0]
    text = text.removeprefix("error: ").strip()
    text = re.sub(r"'?--([a-z0-9-]+)(?: <[A-Z0-9_]+>)?'?", lambda m: m.group(1).replace("-", "_"), text)
    return text


def _document(command: str, options: Dict[str, Any], fmt: str = "json") -> Dict[str, Any]:
    """The command's JSON document (``fmt="json"``)."""
    out = _output(command, options, fmt)
    return cast(Dict[str, Any], json.loads(out))


def _output(command: str, options: Dict[str, Any], fmt: str) -> str:
    """The command's standard output (``--format fmt`` unless ``fmt`` is empty)."""
    words = _words(command, options)
    if fmt:
        words.append(f"--format={fmt}")
    try:
        out = _foadrc.document(words)
    except ValueError as e:
        message = str(e)
        if "Usage:" in message or "try '--help'" in message:
            raise ValueError(_pythonic(message)) from None
        raise
    return out


def _bound(where: str, value: Any) -> str:
    """One end of a range: a real number (not a string, not a bool), in shortest round-trip form."""
    if isinstance(value, (bool, np.bool_, str, bytes)) or not isinstance(value, numbers.Real):
        raise TypeError(f"invalid {where}: expected a number, got {value!r}")
    return repr(float(value)) if not isinstance(value, numbers.Integral) else str(int(value))


def _ranges(uncertain: Any) -> List[str]:
    """``uncertain`` as ``NAME=LO:HI`` texts: one text, a list of them, or a dict
    ``{"b0": (2, 3), ...}`` of ``(lo, hi)`` pairs."""
    if uncertain is None:
        return []
    if isinstance(uncertain, str):
        return [uncertain]
    if isinstance(uncertain, dict):
        out = []
        for name, pair in uncertain.items():
            if not isinstance(name, str):
                raise TypeError(f"invalid uncertain: names are strings, got {type(name).__name__}")
            if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
                raise TypeError(f"invalid uncertain[{name!r}]: expected a (lo, hi) pair of numbers, got {pair!r}")
            lo, hi = (_bound(f"uncertain[{name!r}]", v) for v in pair)
            out.append(f"{name}={lo}:{hi}")
        return out
    items = list(uncertain)
    for item in items:
        if not isinstance(item, str):
            raise TypeError(f"invalid uncertain: expected NAME=LO:HI strings or a dict of (lo, hi) pairs, got {item!r}")
    return items


def _point(kwargs: Dict[str, Any], gains: bool = True) -> Dict[str, Any]:
    """The point's flags; with ``gains`` (a loop analysed at given K, omega_o), a warning when a
    plant of one's own is given without them (the paper's values would be used)."""
    unknown = set(kwargs) - set(_POINT)
    if unknown:
        raise TypeError(f"unknown parameter(s) {sorted(unknown)}; expected some of {list(_POINT)}")
    if gains and kwargs.get("plant") is not None:
        missing = [n for n in ("k", "omega_o") if kwargs.get(n) is None
                   and not (n == "omega_o" and kwargs.get("beta1") is not None)]
        if missing:
            paper = {"k": "K = 150", "omega_o": "omega_o = 400"}
            warnings.warn(f"{', '.join(missing)} not given with a plant of your own: the paper's "
                          f"{' and '.join(paper[n] for n in missing)} are used (tune chooses them)",
                          UserWarning, stacklevel=3)
    return {name: kwargs[name] for name in _POINT if name in kwargs}
