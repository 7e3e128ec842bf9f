#!/usr/bin/env python3
"""Independent high-precision reference for foadrc on user plants and input delays.

The closed-loop interconnection matrix of each controller is typed again here (as in
make_reference.py) with the plant row [D, -N, 0, ...] for a plant N/D given as exact term lists
(coefficient, exponent) -- not parsed from foadrc's expression syntax. Its determinant is taken
with sympy in s, r = s^mu and the formal D, N; then s = w^q, r = w^p', D and N are expanded term
by term (q the least common denominator of mu and every exponent), and all roots in w are found
at 60 digits (numpy starting values, mpmath Newton; see roots_of). Matignon's verdict: stable iff every root has
|arg w| > pi/(2q).

Delays: the characteristic function is P0(w) + exp(-tau s) P1(w) (P1 the terms of N). The
crossing frequencies are the positive roots of |P0(i omega)|^2 - |P1(i omega)|^2, found by
the same root finder on the real polynomial in t (w = t e^{i pi/(2q)}) at 60 digits, and the smallest delay at
each solves exp(-i omega tau) = -P0/P1.

Coefficients are the IEEE doubles foadrc receives, converted exactly to rationals.

Run:  python3 tests/reference/make_plant_reference.py > tests/reference/plant_reference.json
Needs: sympy, mpmath, numpy (not runtime dependencies of foadrc). Takes a few minutes.
"""
import json
import math
import sys
from fractions import Fraction

import mpmath as mp
import numpy as np
import sympy as sp

mp.mp.dps = 60
s, r, Dp, Np, b, K, beta1, beta2 = sp.symbols("s r D N b K beta1 beta2")


def characteristic(controller):
    d = s if controller in ("iadrc", "ifadrc") else r
    rows = [
        [Dp, -Np, 0, 0, 0],
        [0, 0, 1, K, 0],
        [0, b, -1, 0, 1],
        [0 - beta1, -b, 0, d + beta1, -1],
        [-beta2, 0, 0, beta2, d],
    ]
    if controller == "ifadrc":
        rows = [row + [0] for row in rows]
        rows[2][5] = 1
        rows[3][5] = -1
        rows.append([0, 0, 0, -(s - r), 0, 1])
    return sp.Poly(sp.expand(sp.Matrix(rows).det()), s, r, Dp, Np)


CHAR = {c: characteristic(c) for c in ("iadrc", "fadrc", "ifadrc")}

# (foadrc expression, numerator terms, denominator terms); terms are (coefficient, exponent)
# with coefficients as the decimal text foadrc reads and exponents as exact fractions.
F = Fraction
PLANTS = [
    ("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)", [("1", F(0))],
     [("14994", F(131, 100)), ("6009.5", F(97, 100)), ("1.69", F(0))]),
    ("(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)", [("2", F(1, 2)), ("1", F(0))],
     [("1", F(3, 2)), ("3", F(1, 2)), ("4", F(0))]),
    ("1/(s^1.5 + 3*s^0.5 + 4)", [("1", F(0))], [("1", F(3, 2)), ("3", F(1, 2)), ("4", F(0))]),
    ("1/(s^0.9 + 10)", [("1", F(0))], [("1", F(9, 10)), ("10", F(0))]),
    ("1/(s^0.75 + 2)", [("1", F(0))], [("1", F(3, 4)), ("2", F(0))]),
    ("1/(s^2 + 0.5*s^1.2 + 1)", [("1", F(0))], [("1", F(2)), ("0.5", F(6, 5)), ("1", F(0))]),
    ("1/(s^1.6 + 10*s)", [("1", F(0))], [("1", F(8, 5)), ("10", F(1))]),
    ("3/(0.8*s^2.2 + 0.5*s^0.9 + 1)", [("3", F(0))],
     [("0.8", F(11, 5)), ("0.5", F(9, 10)), ("1", F(0))]),
    ("1/(s^0.8 - 5)", [("1", F(0))], [("1", F(4, 5)), ("-5", F(0))]),
    ("(s^0.3 + 2)/(s^1.1 + 4*s^0.3 + 3)", [("1", F(3, 10)), ("2", F(0))],
     [("1", F(11, 10)), ("4", F(3, 10)), ("3", F(0))]),
    ("2/(s + 1)", [("2", F(0))], [("1", F(1)), ("1", F(0))]),
    ("1/(0.01*s^1.8 + s^0.8 + 10)", [("1", F(0))],
     [("0.01", F(9, 5)), ("1", F(4, 5)), ("10", F(0))]),
    ("0.5/(s^0.7 + 0.2*s^0.35 + 1)", [("0.5", F(0))],
     [("1", F(7, 10)), ("0.2", F(7, 20)), ("1", F(0))]),
]


def exact(x):
    """The double foadrc receives, exactly."""
    return sp.Rational(Fraction(float(x)))


def params_of(b_=1.0, K_=150.0, omega_o=400.0):
    om = float(omega_o)
    return {"b": float(b_), "K": float(K_), "beta1": 2.0 * om, "beta2": om * om}


def parts(controller, mu, plant, params):
    """(q, p', P0, P1) with P0, P1 dicts power -> mpf (P0: terms of D, P1: terms of N)."""
    _, num, den = plant
    mu_f = Fraction(mu)
    q = mu_f.denominator
    for _, e in num + den:
        q = q * e.denominator // math.gcd(q, e.denominator)
    p_mu = mu_f.numerator * (q // mu_f.denominator)
    subs = {b: exact(params["b"]), K: exact(params["K"]), beta1: exact(params["beta1"]),
            beta2: exact(params["beta2"])}
    p0, p1 = {}, {}
    for (i, j, kd, kn), c in CHAR[controller].terms():
        cv = sp.Rational(c.subs(subs))
        base = q * i + p_mu * j
        side, target = (den, p0) if kd == 1 else (num, p1)
        assert kd + kn == 1
        for coef, e in side:
            power = base + int(e * q)
            val = cv * exact(coef)
            target[power] = target.get(power, 0) + val
    conv = lambda d: {k: mp.mpf(v.p) / mp.mpf(v.q) for k, v in d.items() if v != 0}
    return q, p_mu, conv(p0), conv(p1)


def merged(p0, p1):
    out = dict(p0)
    for k, v in p1.items():
        out[k] = out.get(k, mp.mpf(0)) + v
    return {k: v for k, v in out.items() if v != 0}


def roots_of(coefs):
    """(multiplicity of w = 0, all other roots at 60 digits).

    Degrees here reach ~330, where mpmath.polyroots takes hours. The polynomial is sparse (a few
    terms), so: scale w = c v (c = |a_0/a_n|^(1/n)), starting values from numpy.roots (LAPACK's
    balanced companion eigenvalues, independent of faer), then Newton at 60 digits on the sparse
    polynomial until the step is below 1e-45 relative. The set is accepted only if the n polished
    roots are pairwise distinct (then they are all n roots).
    """
    low = min(coefs)
    shifted = {e - low: c for e, c in coefs.items()}
    n = max(shifted)
    if n == 0:
        return low, []
    c = (abs(shifted[0]) / abs(shifted[n])) ** (mp.mpf(1) / n)
    scaled = {e: v * c ** e for e, v in shifted.items()}
    top = max(abs(v) for v in scaled.values())
    scaled = {e: v / top for e, v in scaled.items()}
    dense = np.zeros(n + 1)
    for e, v in scaled.items():
        dense[n - e] = float(v)
    starts = np.roots(dense)
    ev = lambda z: mp.fsum(v * z ** e for e, v in scaled.items())
    dev = lambda z: mp.fsum(e * v * z ** (e - 1) for e, v in scaled.items() if e > 0)
    roots = []
    for z0 in starts:
        z = mp.mpc(complex(z0))
        for _ in range(200):
            step = ev(z) / dev(z)
            z -= step
            if abs(step) < mp.mpf(10) ** -45 * max(abs(z), 1):
                break
        else:
            raise RuntimeError(f"Newton did not converge from {z0}")
        roots.append(z)
    for i in range(n):
        for j in range(i):
            if abs(roots[i] - roots[j]) < mp.mpf(10) ** -30 * abs(roots[i]):
                raise RuntimeError("two starts converged to one root: the set is incomplete")
    return low, [z * c for z in roots]


def analyse(controller, mu, plant, params):
    q, p_mu, p0, p1 = parts(controller, mu, plant, params)
    low, roots = roots_of(merged(p0, p1))
    theta = mp.pi / (2 * q)
    margin = min(abs(mp.arg(z)) for z in roots) - theta
    inside = sum(1 for z in roots if abs(mp.arg(z)) < theta)
    verdict = "unstable" if inside > 0 else ("marginal" if low > 0 else "stable")
    return {
        "controller": controller, "mu": mu, "plant": plant[0], "q": q, "p": p_mu,
        "params": params, "verdict": verdict, "margin": mp.nstr(margin, 25),
        "unstable_count": inside, "degree": max(merged(p0, p1)),
        "roots": sorted(([mp.nstr(z.real, 25), mp.nstr(z.imag, 25)] for z in roots),
                        key=lambda t: (float(t[0]), float(t[1]))),
    }


def crossings(controller, mu, plant, params):
    """Crossing frequencies and their smallest delays, at 60 digits."""
    q, _, p0, p1 = parts(controller, mu, plant, params)
    phi = mp.pi / (2 * q)
    h = {}
    for sign, p in ((1, p0), (-1, p1)):
        for j, cj in p.items():
            for k, ck in p.items():
                h[j + k] = h.get(j + k, mp.mpf(0)) + sign * cj * ck * mp.cos((j - k) * phi)
    h = {k: v for k, v in h.items() if abs(v) > 0}
    _, roots = roots_of(h)
    ev = lambda p, w: mp.fsum(c * w ** e for e, c in p.items())
    out = []
    for z in roots:
        if abs(z.imag) > mp.mpf(10) ** -30 * abs(z) or z.real <= 0:
            continue
        t = z.real
        w = t * mp.expj(phi)
        omega = t ** q
        theta = mp.arg(-ev(p0, w) / ev(p1, w))
        phase = (-theta) % (2 * mp.pi)
        out.append({"omega": mp.nstr(omega, 25), "delay": mp.nstr(phase / omega, 25)})
    out.sort(key=lambda c: float(c["omega"]))
    return out


def margin_of(controller, mu, plant, make, x):
    return mp.mpf(analyse(controller, mu, plant, make(x))["margin"])


def boundary(controller, mu, plant, make, lo, hi):
    mlo = margin_of(controller, mu, plant, make, lo)
    mhi = margin_of(controller, mu, plant, make, hi)
    if mlo * mhi > 0:
        return None
    for _ in range(55):
        mid = math.sqrt(lo * hi)
        if mid in (lo, hi):
            break
        mm = margin_of(controller, mu, plant, make, mid)
        if (mm > 0) == (mlo > 0):
            lo, mlo = mid, mm
        else:
            hi = mid
    return math.sqrt(lo * hi)


def main():
    cases, delays = [], []
    designs = [
        ("0.8", params_of()),
        ("0.8", params_of(b_=0.2, omega_o=50)),
        ("0.5", params_of(b_=2.0, K_=20.0, omega_o=100)),
    ]
    by_text = {p[0]: p for p in PLANTS}
    for c in ("iadrc", "fadrc", "ifadrc"):
        for plant in PLANTS:
            for mu, prm in designs:
                if plant[0].startswith("1/(14994") and mu != "0.8":
                    continue  # degree ~330: one design is enough for the slowest plant
                cases.append(analyse(c, mu, plant, prm))
                print(f"{c} {plant[0]} mu={mu}: {cases[-1]['verdict']} degree {cases[-1]['degree']}",
                      file=sys.stderr)
        # Near-boundary cases on a low-degree plant: the critical K and the critical b.
        plant = by_text["1/(s^1.5 + 3*s^0.5 + 4)"]
        for make, lo, hi in [(lambda x: params_of(K_=x), 31.6, 100.0),
                             (lambda x: params_of(b_=x), 0.316, 1.0)]:
            xc = boundary(c, "0.5", plant, make, lo, hi)
            if xc is None:
                continue
            for rel in (-1e-6, 1e-6):
                case = analyse(c, "0.5", plant, make(xc * (1 + rel)))
                case["near_boundary"] = True
                cases.append(case)
        # Critical delays of loops stable without delay.
        for text, mu, prm in [
            ("b0/(s^mu + a0)", "0.8", params_of()),
            ("1/(s^0.9 + 10)", "0.8", params_of()),
            ("(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)", "0.5", params_of(b_=2.0, K_=20.0, omega_o=100)),
            ("1/(s^2 + 0.5*s^1.2 + 1)", "0.8", params_of()),
        ]:
            plant = by_text.get(text, (text, [("1", F(0))], [("1", F(4, 5)), ("10", F(0))]))
            delays.append({"controller": c, "mu": mu, "plant": text, "params": prm,
                           "delay_free": analyse(c, mu, plant, prm)["verdict"],
                           "crossings": crossings(c, mu, plant, prm)})
    print(json.dumps({"generator": "tests/reference/make_plant_reference.py (sympy det + numpy starts + mpmath Newton, 60 digits)",
                      "cases": cases, "delays": delays}, indent=1))


if __name__ == "__main__":
    main()
