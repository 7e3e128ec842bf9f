#!/usr/bin/env python3
"""Independent high-precision reference for foadrc's stability analysis.

Builds the closed-loop interconnection matrix of each controller from the paper's equations
(typed again here, independently of the Rust code), takes its determinant with sympy, substitutes
s = w^q, r = s^mu = w^p, and finds all roots in w with mpmath.polyroots at 60 digits. The verdict
is Matignon's: stable iff every root has |arg w| > pi/(2q). Near-boundary cases are located by
bisection on a parameter at high precision and placed at a relative offset of 1e-6 on each side.

Run:  python3 tests/reference/make_reference.py > tests/reference/stability_reference.json
Needs: sympy, mpmath (not runtime dependencies of foadrc).
"""
import json
from fractions import Fraction

import mpmath as mp
import sympy as sp

mp.mp.dps = 60
s, r, a0, b0, b, K, beta1, beta2 = sp.symbols("s r a0 b0 b K beta1 beta2")


def characteristic(controller):
    # Unknowns: y, u, u0, z1, z2 (, q_hat). Rows: plant, P law, compensation, observer z1, z2 (, q_hat).
    d = s if controller in ("iadrc", "ifadrc") else r
    rows = [
        [r + a0, -b0, 0, 0, 0],
        [0, 0, 1, K, 0],
        [0, b, -1, 0, 1],
        [-beta1, -b, 0, d + beta1, -1],
        [-beta2, 0, 0, beta2, d],
    ]
    if controller == "ifadrc":
        rows = [row + [0] for row in rows]
        rows[2][5] = 1  # b u - u0 + z2 + q_hat = 0
        rows[3][5] = -1  # s z1 - z2 - b u - q_hat - beta1 (y - z1) = 0
        rows.append([0, 0, 0, -(s - r), 0, 1])  # q_hat = (s - r) z1
    return sp.Poly(sp.expand(sp.Matrix(rows).det()), s, r)


CHAR = {c: characteristic(c) for c in ("iadrc", "fadrc", "ifadrc")}


def w_coefficients(controller, p, q, params):
    poly = CHAR[controller]
    subs = {a0: params["a0"], b0: params["b0"], b: params["b"], K: params["K"],
            beta1: params["beta1"], beta2: params["beta2"]}
    coefs = {}
    for (i, j), c in poly.terms():
        power = q * i + p * j
        val = mp.mpf(sp.Rational(c.subs(subs)).p) / mp.mpf(sp.Rational(c.subs(subs)).q)
        coefs[power] = coefs.get(power, mp.mpf(0)) + val
    return coefs


def analyse(controller, mu, params):
    fr = Fraction(mu).limit_denominator(100)
    p, q = fr.numerator, fr.denominator
    coefs = w_coefficients(controller, p, q, params)
    coefs = {e: c for e, c in coefs.items() if c != 0}
    low = min(coefs)
    n = max(coefs) - low
    dense = [coefs.get(low + n - k, mp.mpf(0)) for k in range(n + 1)]  # highest first
    roots = mp.polyroots(dense, maxsteps=400, extraprec=200) if n > 0 else []
    theta = mp.pi / (2 * q)
    margin = min(abs(mp.arg(z)) for z in roots) - theta if roots else None
    inside = sum(1 for z in roots if abs(mp.arg(z)) < theta)
    if low > 0:
        verdict = "unstable" if inside > 0 else "marginal"
    else:
        verdict = "unstable" if inside > 0 else "stable"
    return {
        "controller": controller,
        "mu": mu,
        "p": p,
        "q": q,
        "params": {k: float(v) for k, v in params.items()},
        "verdict": verdict,
        "margin": mp.nstr(margin, 25) if margin is not None else None,
        "unstable_count": inside,
        "zero_roots": low,
        "roots": sorted(([mp.nstr(z.real, 25), mp.nstr(z.imag, 25)] for z in roots),
                        key=lambda t: (float(t[0]), float(t[1]))),
    }


def params_of(a0_=10, b0_=1, b_=None, K_=150, omega_o=400):
    """Parameters as IEEE doubles (what foadrc receives), each converted *exactly* to a rational.

    beta1 = 2 omega_o and beta2 = omega_o^2 are rounded to doubles as foadrc rounds them.
    """
    b_ = b0_ if b_ is None else b_
    om = float(omega_o)
    floats = {"a0": float(a0_), "b0": float(b0_), "b": float(b_), "K": float(K_),
              "beta1": 2.0 * om, "beta2": om * om}
    return {k: sp.Rational(v) for k, v in floats.items()}


def margin_of(controller, mu, params):
    # make(x) receives an mpf; parameters are rounded to doubles inside params_of.
    return mp.mpf(analyse(controller, mu, params)["margin"])


def boundary(controller, mu, make, lo, hi):
    """Bisection on a scalar x for the sign change of the margin of make(x)."""
    mlo = margin_of(controller, mu, make(lo))
    mhi = margin_of(controller, mu, make(hi))
    if mlo * mhi > 0:
        return None
    for _ in range(60):
        mid = (lo + hi) / 2
        if float(mid) in (float(lo), float(hi)):
            break
        mm = margin_of(controller, mu, make(mid))
        if (mm > 0) == (mlo > 0):
            lo, mlo = mid, mm
        else:
            hi = mid
    return (lo + hi) / 2


def main():
    cases = []
    boundaries = []
    for c in ("iadrc", "fadrc", "ifadrc"):
        base = [
            ("0.8", params_of()),
            ("0.6", params_of()),
            ("0.5", params_of()),
            ("0.9", params_of()),
            ("0.3", params_of()),
            ("0.75", params_of()),
            ("0.45", params_of()),
            ("0.8", params_of(a0_=-20)),
            ("0.8", params_of(a0_=50)),
            ("0.8", params_of(b_=0.2)),
            ("0.8", params_of(b_=5)),
            ("0.8", params_of(b_=20)),
            ("0.8", params_of(omega_o=5)),
            ("0.8", params_of(omega_o=20)),
            ("0.8", params_of(omega_o=2000)),
            ("0.8", params_of(K_=1)),
            ("0.8", params_of(K_=1000)),
            ("0.8", params_of(K_=0)),
            ("0.6", params_of(a0_=-10, b_=10, omega_o=20)),
            ("0.6", params_of(a0_=-50, omega_o=5)),
            ("0.8", params_of(a0_=-30, b_=40, omega_o=10)),
            ("0.7", params_of(a0_=-100, K_=5, omega_o=2)),
        ]
        for mu, prm in base:
            cases.append(analyse(c, mu, prm))
        # Near-boundary cases: the critical b for an unstable plant, and the critical omega_o.
        for mu, make, lo, hi, vary, fixed in [
            ("0.8", lambda x: params_of(a0_=-10, b_=x, omega_o=20), 1, 1000, "b",
             {"a0": -10.0, "b0": 1.0, "K": 150.0, "omega_o": 20.0}),
            ("0.6", lambda x: params_of(a0_=-20, omega_o=x), 0.5, 400, "omega_o",
             {"a0": -20.0, "b0": 1.0, "b": 1.0, "K": 150.0}),
        ]:
            xc = boundary(c, mu, make, mp.mpf(lo), mp.mpf(hi))
            if xc is None:
                continue
            boundaries.append({"controller": c, "mu": mu, "vary": vary, "from": lo, "to": hi,
                               "fixed": fixed, "critical": mp.nstr(xc, 20)})
            for rel in (mp.mpf("-1e-6"), mp.mpf("1e-6")):
                x = xc * (1 + rel)
                case = analyse(c, mu, make(float(x)))
                case["near_boundary"] = True
                cases.append(case)
    print(json.dumps({"generator": "tests/reference/make_reference.py (sympy det + mpmath.polyroots, 60 digits)",
                      "cases": cases, "boundaries": boundaries}, indent=1))


if __name__ == "__main__":
    main()
