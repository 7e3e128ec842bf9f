#!/usr/bin/env python3
"""numpy.linalg.eigvals on the same companion matrices as benches/sweep.rs (IFADRC, eq. 15).

Run: pip install numpy && python3 benches/numpy_eigvals.py
(numpy is a benchmark dependency only.) Prints seconds per verdict-equivalent eigenvalue call.
On machines that set OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE, unset both for this command only.
"""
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


def companions(p, q, n_grid):
    mats = []
    for K in np.logspace(0, 4, n_grid):
        for w in np.logspace(0, 5, n_grid):
            c = ifadrc_coefficients(p, q, 10.0, 1.0, 1.0, K, 2 * w, w * w)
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


if __name__ == "__main__":
    main()
