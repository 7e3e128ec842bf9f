#!/usr/bin/env python3
"""foadrc.sweep (the Python package) against numpy's batched eigvals, in one process (issue 15).

Run: pip install ./python numpy && python3 benches/python_sweep.py
The same 400 x 400 IFADRC points as benches/numpy_eigvals.py (K log 1..1e4, omega_o log 1..1e5,
a0 = -10, mu = 0.8): foadrc.sweep with threads=1 (certified verdicts, margins and poles, numpy
arrays out) against np.linalg.eigvals on the 160 000 companion matrices (no certificate), one
thread each (OPENBLAS_NUM_THREADS=1). Prints both times and the ratio; best of 3 for both.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numpy_eigvals import companions  # noqa: E402

import foadrc  # noqa: E402


def best_of(f, n=3):
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    n = 400
    k, w = np.meshgrid(np.logspace(0, 4, n), np.logspace(0, 5, n), indexing="ij")
    k, w = k.ravel(), w.ravel()
    mats = companions(4, 5, n, a0=-10.0)
    ours = best_of(lambda: foadrc.sweep("ifadrc", k=k, omega_o=w, a0=-10.0, threads=1))
    theirs = best_of(lambda: np.linalg.eigvals(mats))
    r = foadrc.sweep("ifadrc", k=k, omega_o=w, a0=-10.0, threads=1)
    print(f"{len(k)} IFADRC points, one thread: foadrc.sweep {ours:.2f} s "
          f"({ours / len(k) * 1e6:.2f} us/point, {int(r['certified'].sum())} certified), "
          f"numpy batched eigvals {theirs:.2f} s: {theirs / ours:.1f}x")


if __name__ == "__main__":
    main()
