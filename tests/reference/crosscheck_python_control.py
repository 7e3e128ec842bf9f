#!/usr/bin/env python3
"""Cross-check of `foadrc margins` against python-control's stability_margins where it applies:
integer-order loops (mu = 1, integer plants), where L(s) is an ordinary rational function.

The loop broken at the plant input is L = G H with H = -U/Y of the controller alone; H is derived
here with sympy from the controller's block equations typed again (IESO, eq. 8, with mu = 1 the
FESO is the same observer), G from the plant's coefficients. python-control's stability_margins
(returnall) gives every crossing; foadrc's JSON gives its own. Prints a table and exits non-zero
on a disagreement beyond 1e-6 relative (python-control's root finding is in double precision on
expanded polynomials).

Run:  python3 tests/reference/crosscheck_python_control.py [path/to/foadrc]
Needs: sympy, numpy, control (pip install control), and a release build of foadrc.
"""
import json
import subprocess
import sys

import control
import numpy as np
import sympy as sp

s = sp.symbols("s")
FOADRC = sys.argv[1] if len(sys.argv) > 1 else "target/release/foadrc"


def feedback_h(b, K, omega_o):
    """H = -U/Y of the IESO controller (u0 = K (v - z1), b u = u0 - z2), v = 0."""
    beta1, beta2 = 2 * omega_o, omega_o ** 2
    y = sp.symbols("y")
    u, z1, z2 = sp.symbols("u z1 z2")
    eqs = [
        sp.Eq(s * z1, z2 + b * u + beta1 * (y - z1)),
        sp.Eq(s * z2, beta2 * (y - z1)),
        sp.Eq(b * u, K * (0 - z1) - z2),
    ]
    sol = sp.solve(eqs, [u, z1, z2], dict=True)[0]
    return sp.simplify(-sol[u] / y)


def tf_of(expr):
    num, den = sp.fraction(sp.together(expr))
    n = [float(c) for c in sp.Poly(num, s).all_coeffs()]
    d = [float(c) for c in sp.Poly(den, s).all_coeffs()]
    return control.tf(n, d)


CASES = [
    # (plant text for foadrc, plant as a sympy expression, b, K, omega_o)
    ("2/(s + 1)", 2 / (s + 1), 2.0, 150.0, 400.0),
    ("1/(s^2 + 0.5*s + 1)", 1 / (s ** 2 + 0.5 * s + 1), 1.0, 20.0, 100.0),
    ("1/(s^3 + 3*s^2 + 3*s + 1)", 1 / (s ** 3 + 3 * s ** 2 + 3 * s + 1), 1.0, 5.0, 30.0),
    ("4/(s^2 + 2*s)", 4 / (s ** 2 + 2 * s), 4.0, 10.0, 50.0),
]


def main():
    worst = 0.0
    for text, g, b, K, w in CASES:
        L = tf_of(g * feedback_h(b, K, w))
        gm, pm, sm, wpc, wgc, wms = control.stability_margins(L, returnall=True)
        out = subprocess.run([FOADRC, "margins", "--controller", "iadrc", "--mu", "1", "--plant", text,
                              "--b", str(b), "--k", str(K), "--omega-o", str(w), "--format", "json"],
                             capture_output=True, text=True, check=True)
        m = json.loads(out.stdout)
        mine_wgc = [c["omega"] for c in m["gain_crossovers"]]
        mine_pm = [c["phase_margin_deg"] for c in m["gain_crossovers"]]
        mine_wpc = [c["omega"] for c in m["phase_crossovers"]]
        mine_gm = [10 ** (c["gain_margin_db"] / 20) for c in m["phase_crossovers"]]
        theirs_pm = [((p + 180) % 360) - 180 for p in pm]
        pairs = [("wgc", sorted(wgc), sorted(mine_wgc)), ("pm", theirs_pm, mine_pm),
                 ("wpc", sorted(w_ for w_, g_ in zip(wpc, gm) if 1 / g_ >= 1e-3), sorted(mine_wpc)),
                 ("gm", [g_ for g_ in gm if 1 / g_ >= 1e-3], mine_gm),
                 ("sm", [min(sm)] if len(sm) else [], [m["sm"]] if m["omega_ms"] is not None else [])]
        print(f"{text}: b {b} K {K} omega_o {w}")
        for name, a, bb in pairs:
            a, bb = list(np.atleast_1d(a)), list(bb)
            if len(a) != len(bb):
                print(f"  {name}: python-control {a} vs foadrc {bb}: DIFFERENT COUNTS")
                worst = float("inf")
                continue
            for x, y in zip(a, bb):
                rel = abs(x - y) / max(abs(x), 1e-12)
                worst = max(worst, rel)
                print(f"  {name}: python-control {x:.12g}  foadrc {y:.12g}  rel {rel:.1e}")
    print(f"largest relative difference: {worst:.2e}")
    sys.exit(0 if worst < 1e-6 else 1)


if __name__ == "__main__":
    main()
