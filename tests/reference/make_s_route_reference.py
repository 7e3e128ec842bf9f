"""Reference for tests/s_route.rs: verdicts of seeded random loops k e^{-tau s}/(T s^alpha + 1)
under IADRC, FADRC and IFADRC, with exponents at hundredths and thousandths (q = 10 ... 1000),
with and without a delay, computed in `s` with the exponents as typed: the argument principle on
the determinant of the controller's block equations at each `j omega`
(`make_delayed_margins_reference.py`: `Loop`, `verdict`), no polynomial in `w`.

Run: python3 tests/reference/make_s_route_reference.py > tests/reference/s_route_reference.json
"""

import json
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import make_delayed_margins_reference as ref  # noqa: E402

N_LOOPS = 240


def draw(rng):
    alpha = rng.choice([round(rng.uniform(0.3, 1.6), 2), round(rng.uniform(0.3, 1.6), 3)])
    mu = rng.choice(["0.5", "0.6", "0.7", "0.8", "0.9", "1"])
    controller = rng.choice(["iadrc", "fadrc", "ifadrc"])
    k, T = round(rng.uniform(0.5, 4.0), 2), round(rng.uniform(0.5, 8.0), 2)
    b = round(k / T * rng.uniform(0.7, 1.4), 4)
    omega_o = round(10 ** rng.uniform(-0.5, 1.0), 3)
    K = round(omega_o * rng.uniform(0.05, 1.0), 3)
    tau = rng.choice([0.0, round(rng.uniform(0.01, 1.5), 3)])
    return controller, mu, alpha, k, T, b, K, omega_o, tau


def main():
    rng = random.Random(37)
    out = []
    for i in range(N_LOOPS):
        controller, mu, alpha, k, T, b, K, omega_o, tau = draw(rng)
        loop = ref.Loop(controller, mu, alpha, ref.params(b, K, omega_o), tau,
                        plant=ref.first_order(alpha, k, T))
        try:
            count = ref.verdict(loop)
        except RuntimeError as e:
            print(f"loop {i}: skipped ({e})", file=sys.stderr)
            continue
        case = {"controller": controller, "mu": mu, "alpha": alpha, "k": k, "T": T, "b": b,
                "K": K, "omega_o": omega_o, "delay": tau, "unstable_count": count}
        print(f"loop {i}: {case}", file=sys.stderr)
        out.append(case)
    json.dump({"generator": "tests/reference/make_s_route_reference.py", "seed": 37,
               "cases": out}, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
