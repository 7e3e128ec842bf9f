#!/usr/bin/env python3
"""Independent reference for the adversarial cases of "certified must never be wrong" (issue 36).

The loop: IADRC, mu = 0.8, K = 1, omega_o = 1, plant k/(T s^1.05), with (k, b) = (1, 0.1) and
(1e-300, 1e-301) -- the same k/b = 10 at scales no double product can hold. Each sample's count
of right-half-plane roots comes from the argument principle in s on the determinant of the
interconnection matrix (make_delayed_margins_reference.py: block equations typed again, no
polynomial in w), evaluated in mpmath at 30 digits, whose exponent range has no underflow.

Run:  python3 tests/reference/make_extreme_reference.py > tests/reference/extreme_reference.json
Needs: mpmath. Takes about a minute.
"""
import json
import sys

import mpmath as mp

sys.path.insert(0, __file__.rsplit("/", 1)[0])
import make_delayed_margins_reference as ref  # noqa: E402

SCALES = [("ordinary", 1.0, 0.1), ("tiny", 1e-300, 1e-301)]
T_VALUES = [1.0, 0.5, 0.1, 0.05, 0.03, 0.0219, 0.02186, 0.01, 0.001, 1e-5, 1e-10, 1e-20,
            2e-30, 1.5e-30, 1e-30]


def count(k, b, T):
    plant = ([(k, 0.0)], [(T, 1.05)])
    loop = ref.Loop("iadrc", "0.8", None, {"b": b, "K": 1.0, "omega_o": 1.0}, 0.0, plant=plant)
    return ref.verdict(loop, ref.EXACT, w_end=mp.mpf(10) ** 80)


# A conditionally stable loop (README "Margins"): IADRC, mu = 0.8, K = 150, omega_o = 400,
# b = 0.2 on b0/(s^1.5 + 3 s^0.5 + 4): stable only for b0 between two boundaries.
B0_VALUES = [0.3, 0.45, 0.5, 0.52, 0.55, 0.6, 1.0, 3.0, 10.0, 15.0, 17.0, 18.0, 20.0, 30.0]


def conditional(b0):
    plant = ([(b0, 0.0)], [(1.0, 1.5), (3.0, 0.5), (4.0, 0.0)])
    loop = ref.Loop("iadrc", "0.8", None, {"b": 0.2, "K": 150.0, "omega_o": 400.0}, 0.0,
                    plant=plant)
    return ref.verdict(loop, ref.EXACT, w_end=mp.mpf(10) ** 12)


def main():
    conditionally = []
    for b0 in B0_VALUES:
        n = conditional(b0)
        conditionally.append({"b0": b0, "unstable_count": n})
        print(f"conditionally stable loop, b0 = {b0}: {n} right-half-plane roots", file=sys.stderr)
    rows = []
    for name, k, b in SCALES:
        for T in T_VALUES:
            n = count(k, b, T)
            rows.append({"scale": name, "k": k, "b": b, "T": T, "unstable_count": n})
            print(f"{name} T = {T}: {n} right-half-plane roots", file=sys.stderr)
    json.dump({"generator": "tests/reference/make_extreme_reference.py", "samples": rows,
               "conditionally_stable": conditionally},
              sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
