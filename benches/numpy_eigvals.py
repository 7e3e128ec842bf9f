#!/usr/bin/env python3
"""numpy.linalg.eigvals on the same companion matrices as benches/sweep.rs (IFADRC, eq. 15).

Run: pip install numpy && python3 benches/numpy_eigvals.py [path/to/foadrc]
(numpy is a benchmark dependency only.) Prints seconds per verdict-equivalent eigenvalue call,
then the end-to-end comparison of issue 14: the 400 x 400 IFADRC sweep (K x omega_o, a0 = -10)
as a whole `foadrc sweep --threads 1 --out DIR` process (certified verdicts, the Parquet dataset
and the maps) against numpy's batched eigvals on the same 160 000 companion matrices (no
certificate, no files), both in this script, one thread (OPENBLAS_NUM_THREADS=1 is set).
On machines that set OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE, unset both for this command only.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np


def ifadrc_coefficients(p, q, a0, b0, b, K, beta1, beta2):
    """eq. 15 (equal to the derived polynomial, see tests/derivation.rs); highest power first."""
    n = 2 * q + p
    c = np.zeros(n + 1)
    for power, value in [(2 * q + p, b), (2 * q, b0 * beta1 + a0 * b), (q + p, b * K + beta1 * b - beta1 * b0),
                         (q, a0 * b * beta1 + a0 * b * K + K * b0 * beta1 + b0 * beta2), (0, b0 * beta2 * K)]:
        c[n - power] += value
    return c


def companions(p, q, n_grid, a0=10.0):
    mats = []
    for K in np.logspace(0, 4, n_grid):
        for w in np.logspace(0, 5, n_grid):
            c = ifadrc_coefficients(p, q, a0, 1.0, 1.0, K, 2 * w, w * w)
            c = c / c[0]
            n = len(c) - 1
            m = np.zeros((n, n))
            m[0, :] = -c[1:]
            m[np.arange(1, n), np.arange(0, n - 1)] = 1.0
            mats.append(m)
    return np.array(mats)


def main():
    for label, (p, q), n_grid in [("deg14", (4, 5), 100), ("deg273", (73, 100), 10)]:
        mats = companions(p, q, n_grid)
        t0 = time.perf_counter()
        np.linalg.eigvals(mats)  # batched
        dt = time.perf_counter() - t0
        print(f"{label}: {len(mats)} companion matrices, batched eigvals {dt / len(mats) * 1e6:.1f} us each")
    end_to_end(sys.argv[1] if len(sys.argv) > 1 else "target/release/foadrc")


def end_to_end(foadrc):
    """The whole foadrc process with --out against numpy on the same matrices."""
    mats = companions(4, 5, 400, a0=-10.0)
    t0 = time.perf_counter()
    np.linalg.eigvals(mats)
    numpy_s = time.perf_counter() - t0
    out = tempfile.mkdtemp(prefix="foadrc-bench-")
    shutil.rmtree(out)
    cmd = [foadrc, "sweep", "--controller", "ifadrc", "--axis", "K=log:1:10000:400",
           "--axis", "omega_o=log:1:100000:400", "--a0", "-10", "--threads", "1",
           "--out", out, "--quiet"]
    best = float("inf")
    for _ in range(3):
        shutil.rmtree(out, ignore_errors=True)
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    size = sum(os.path.getsize(os.path.join(out, "chunks", f)) for f in os.listdir(os.path.join(out, "chunks")))
    shutil.rmtree(out, ignore_errors=True)
    print(f"400 x 400 IFADRC sweep, one thread: foadrc whole process with --out {best:.2f} s "
          f"(dataset {size / 160000:.1f} bytes/row), numpy batched eigvals {numpy_s:.2f} s: "
          f"{numpy_s / best:.1f}x")


if __name__ == "__main__":
    main()
