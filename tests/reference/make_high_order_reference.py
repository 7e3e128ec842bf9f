#!/usr/bin/env python3
"""Independent reference for the loops whose order is above one (1 < mu < 2), at 30 digits.

Two things, each derived here from the block equations, not from foadrc's code:

- the plant's step response S(t) = L^-1[1/(s (s^mu + a0))] (the paper's plant with b0 = 1), by
  mpmath.invertlaplace (Talbot), for the Mittag-Leffler form foadrc's sampled plant uses;
- the continuous closed loop's step response y(t) for IADRC, FADRC and IFADRC on
  b0/(s^mu + a0): at each s the four block equations (zero initial state, V = 1/s)

      plant    (s^mu + a0) Y = b0 U
      IADRC    s Z1 = Z2 + b U + beta1 (Y - Z1),     s Z2 = beta2 (Y - Z1),
               b U = K (V - Z1) - Z2
      FADRC    s^mu Z1 = Z2 + b U + beta1 (Y - Z1),  s^mu Z2 = beta2 (Y - Z1),
               b U = K (V - Z1) - Z2
      IFADRC   s Z1 = K (V - Z1) + beta1 (Y - Z1),   s Z2 = beta2 (Y - Z1),
               b U = K (V - Z1) - Z2 - (s Z1 - s^mu Z1)   (q_hat = z1' - D^mu z1)

  are solved as a 4 x 4 linear system (mpmath LU) and Y(s) inverted by Talbot's method.

Run:  python3 tests/reference/make_high_order_reference.py > tests/reference/high_order_reference.json
Needs: mpmath.
"""
import json

import mpmath as mp

mp.mp.dps = 30

MUS = ["1.2", "1.31", "1.5", "1.8"]
# One design stable for every order and controller (certified by `foadrc stability`).
A0, B0, B, K, OMEGA_O = 10, 1, 5, 1, 20
TIMES = ["0.05", "0.25", "0.5", "1", "2", "3"]
PLANT_TIMES = ["0.01", "0.1", "0.5", "1", "2"]


def closed_loop_y(controller, mu, s):
    beta1, beta2 = 2 * OMEGA_O, OMEGA_O ** 2
    smu = mp.power(s, mu)
    v = 1 / s
    # Unknowns [Y, U, Z1, Z2].
    if controller == "iadrc":
        rows = [[smu + A0, -B0, 0, 0], [-beta1, -B, s + beta1, -1], [-beta2, 0, beta2, s],
                [0, B, K, 1]]
        rhs = [0, 0, 0, K * v]
    elif controller == "fadrc":
        rows = [[smu + A0, -B0, 0, 0], [-beta1, -B, smu + beta1, -1], [-beta2, 0, beta2, smu],
                [0, B, K, 1]]
        rhs = [0, 0, 0, K * v]
    else:
        rows = [[smu + A0, -B0, 0, 0], [-beta1, 0, s + K + beta1, 0], [-beta2, 0, beta2, s],
                [0, B, K + s - smu, 1]]
        rhs = [0, K * v, 0, K * v]
    x = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
    return x[0]


def main():
    cases = []
    for text in MUS:
        mu = mp.mpf(text)
        plant = [mp.nstr(mp.invertlaplace(lambda s: 1 / (s * (mp.power(s, mu) + A0)),
                                          mp.mpf(t), method="talbot"), 20)
                 for t in PLANT_TIMES]
        loops = {}
        for c in ["iadrc", "fadrc", "ifadrc"]:
            loops[c] = [mp.nstr(mp.invertlaplace(lambda s: closed_loop_y(c, mu, s), mp.mpf(t),
                                                 method="talbot"), 20) for t in TIMES]
        cases.append({"mu": text, "plant_step": plant, "y": loops})
    print(json.dumps({
        "generator": "tests/reference/make_high_order_reference.py (mpmath Talbot at 30 digits)",
        "a0": A0, "b0": B0, "b": B, "k": K, "omega_o": OMEGA_O,
        "times": TIMES, "plant_times": PLANT_TIMES, "cases": cases}, indent=1))


if __name__ == "__main__":
    main()
