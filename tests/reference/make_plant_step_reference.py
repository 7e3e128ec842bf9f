#!/usr/bin/env python3
"""Independent reference for foadrc's sampled user plants: step responses at 30 digits.

For a plant N(s) e^{-s tau}/D(s) under a unit held input the exact sampled output is
S(t_n - tau), S = L^-1[N(s)/(s D(s))] (0 for t <= 0). S is computed here by mpmath.invertlaplace
(Talbot's method at 30 digits) for stable plants and from the Mittag-Leffler series
t^mu E_{mu,mu+1}(-a t^mu) (summed at 60 digits) for 1/(s^mu + a) with a < 0 (an unstable plant,
where a contour method cannot be used as is). Plants are typed as term lists, not parsed.

Run:  python3 tests/reference/make_plant_step_reference.py > tests/reference/plant_step_reference.json
Needs: mpmath.
"""
import json
from fractions import Fraction as F

import mpmath as mp

mp.mp.dps = 30

PLANTS = [
    ("1/(s^1.5 + 3*s^0.5 + 4)", [(1, F(0))], [(1, F(3, 2)), (3, F(1, 2)), (4, F(0))], 0.0),
    ("(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)", [(2, F(1, 2)), (1, F(0))],
     [(1, F(3, 2)), (3, F(1, 2)), (4, F(0))], 0.0),
    ("1/(s^2 + 0.5*s^1.2 + 1)", [(1, F(0))], [(1, F(2)), (mp.mpf("0.5"), F(6, 5)), (1, F(0))], 0.0),
    ("3/(0.8*s^2.2 + 0.5*s^0.9 + 1)", [(3, F(0))],
     [(mp.mpf("0.8"), F(11, 5)), (mp.mpf("0.5"), F(9, 10)), (1, F(0))], 0.0),
    ("1/(s^0.9 + 10)", [(1, F(0))], [(1, F(9, 10)), (10, F(0))], 0.37),
    ("(s^0.3 + 2)/(s^1.1 + 4*s^0.3 + 3)", [(1, F(3, 10)), (2, F(0))],
     [(1, F(11, 10)), (4, F(3, 10)), (3, F(0))], 0.125),
]
UNSTABLE = [("1/(s^0.8 - 5)", F(4, 5), -5, 0.0), ("1/(s^0.6 - 2)", F(3, 5), -2, 0.3)]
DT = 0.1  # fs = 10 Hz: times t_n = n DT
N = 31


def side(terms, s):
    return mp.fsum(mp.mpf(c) * (mp.power(s, mp.mpf(e.numerator) / e.denominator) if e else 1)
                   for c, e in terms)


def stable_step(num, den, t):
    return mp.invertlaplace(lambda s: side(num, s) / (s * side(den, s)), t, method="talbot")


def ml_step(mu, a, t):
    """t^mu E_{mu,mu+1}(-a t^mu) by its power series at 60 digits."""
    with mp.workdps(60):
        mu = mp.mpf(mu.numerator) / mu.denominator
        z = -a * t ** mu
        total, k = mp.mpf(0), 0
        while True:
            term = z ** k / mp.gamma(mu * k + mu + 1)
            total += term
            if k > 10 and abs(term) < mp.mpf(10) ** -45 * abs(total):
                break
            k += 1
        return t ** mu * total


def main():
    cases = []
    for text, num, den, tau in PLANTS:
        values = []
        for n in range(N):
            t = mp.mpf(n) * DT - tau
            values.append("0" if t <= 0 else mp.nstr(stable_step(num, den, t), 20))
        cases.append({"plant": text, "delay": tau, "dt": DT, "y": values})
    for text, mu, a, tau in UNSTABLE:
        values = []
        for n in range(N):
            t = mp.mpf(n) * DT - tau
            values.append("0" if t <= 0 else mp.nstr(ml_step(mu, a, t), 20))
        cases.append({"plant": text, "delay": tau, "dt": DT, "y": values})
    print(json.dumps({"generator": "tests/reference/make_plant_step_reference.py (mpmath Talbot at 30 digits; Mittag-Leffler series for unstable plants)",
                      "cases": cases}, indent=1))


if __name__ == "__main__":
    main()
