"""Type stubs of the Rust extension (python/src/lib.rs); use the functions of ``foadrc``."""

from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

OUTPUTS: List[str]
"""The sweep's output columns, in the engine's order."""
DEFAULT_OUTPUTS: int
"""How many of ``OUTPUTS`` a sweep computes by default."""

def document(words: Sequence[str]) -> str:
    """One CLI command's standard output (``words`` are the words after ``foadrc``)."""

def evaluate(
    controllers: Sequence[str],
    params: Sequence[Tuple[str, npt.NDArray[np.float64]]],
    outputs: Sequence[str],
    threads: Optional[int],
    mu: float,
    a0: float,
    b0: float,
    b: Optional[float],
    k: float,
    omega_o: float,
    q_max: int,
    plant: Optional[str],
    delay: float,
    plant_params: Dict[str, float],
    uncertain: Sequence[str],
) -> Dict[str, Union[np.ndarray, Tuple[npt.NDArray[np.int32], List[str]]]]:
    """The sweep engine's rows at the given points, element-wise, as numpy arrays."""

def identify(
    data: Sequence[Sequence[Tuple[str, npt.NDArray[np.float64]]]],
    validate: Optional[Sequence[Tuple[str, npt.NDArray[np.float64]]]],
    words: Sequence[str],
) -> str:
    """``foadrc identify`` on tables of named 1-D columns, one per log (several: a joint fit;
    ``words``: its flags after ``--data``)."""

def library_version() -> str:
    """The version of the Rust library the extension was built from."""
