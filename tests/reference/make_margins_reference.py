#!/usr/bin/env python3
"""Independent 60-digit reference for foadrc's robustness figures (`foadrc margins`).

The loop broken at the plant input is L = e^{-tau s} P1(w)/P0(w) on the ray
w = omega^(1/q) e^{i pi/(2q)}, with P0, P1 the plant-denominator and plant-numerator parts of
the characteristic function, built exactly as in make_plant_reference.py (sympy determinant of the
interconnection matrix typed again, plant row [D, -N, ...]). Here, at 60 digits:

- gain crossovers: positive real roots of |P0|^2 - |P1|^2 in t, phase margin 180 + arg L;
- phase crossovers: without delay, positive real roots of Im(P1 conj P0) in t; with a delay, sign
  changes of Im(e^{-i tau omega} P1 conj P0) on a fine logarithmic grid, each bisected; kept where
  Re L < 0 and |L| >= 1e-3; gain margin -20 log10 |L|;
- Ms = sup |1/(1 + L)|: local maxima of a 4000-point logarithmic grid refined by golden section
  (and the limit 1 as omega -> infinity).

Run:  python3 tests/reference/make_margins_reference.py > tests/reference/margins_reference.json
Needs: sympy, mpmath, numpy.
"""
import json
import sys

import mpmath as mp

sys.path.insert(0, __file__.rsplit("/", 1)[0])
import make_plant_reference as ref  # noqa: E402

mp.mp.dps = 60
F = ref.F
PLANTS = {p[0]: p for p in ref.PLANTS}
PLANTS["b0/(s^mu + a0)"] = ("b0/(s^mu + a0)", [("1", F(0))], [("1", F(4, 5)), ("10", F(0))])

CASES = [
    ("iadrc", "0.8", "b0/(s^mu + a0)", ref.params_of(), 0.0),
    ("fadrc", "0.8", "b0/(s^mu + a0)", ref.params_of(), 0.0),
    ("ifadrc", "0.8", "b0/(s^mu + a0)", ref.params_of(), 0.0),
    # Conditionally stable: three phase crossovers (lower and upper gain margins).
    ("iadrc", "0.8", "1/(s^1.5 + 3*s^0.5 + 4)", ref.params_of(b_=0.2), 0.0),
    ("fadrc", "0.8", "1/(s^1.5 + 3*s^0.5 + 4)", ref.params_of(b_=0.2), 0.0),
    ("ifadrc", "0.8", "1/(s^0.9 + 10)", ref.params_of(), 0.0),
    ("iadrc", "0.5", "(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)", ref.params_of(b_=2.0, K_=20.0, omega_o=100), 0.0),
    ("iadrc", "0.8", "b0/(s^mu + a0)", ref.params_of(), 1e-4),
    ("ifadrc", "0.8", "1/(s^0.9 + 10)", ref.params_of(), 2e-4),
]


def ev(p, w):
    return mp.fsum(c * w ** e for e, c in p.items())


def margins(controller, mu, text, params, tau):
    q, _, p0, p1 = ref.parts(controller, mu, PLANTS[text], params)
    phi = mp.pi / (2 * q)
    ray = lambda t: t * mp.expj(phi)
    loop = lambda t: mp.expj(-tau * t ** q) * ev(p1, ray(t)) / ev(p0, ray(t))
    # Gain crossovers.
    gains = []
    for c in ref.crossings(controller, mu, PLANTS[text], params):
        omega = mp.mpf(c["omega"])
        t = omega ** (mp.mpf(1) / q)
        pm = 180 + mp.degrees(mp.arg(loop(t)))
        if pm > 180:
            pm -= 360
        gains.append({"omega": mp.nstr(omega, 25), "phase_margin_deg": mp.nstr(pm, 25)})
    # Phase crossovers.
    ts = []
    if tau == 0:
        g = {}
        for j, b in p1.items():
            for k, a in p0.items():
                g[j + k] = g.get(j + k, mp.mpf(0)) + b * a * mp.sin((j - k) * phi)
        # sin(k pi) is ~1e-60, not 0, at 60 digits: drop what is zero to that precision.
        top = max(abs(v) for v in g.values())
        g = {e: v for e, v in g.items() if abs(v) > mp.mpf(10) ** -45 * top}
        if g:
            _, roots = ref.roots_of(g)
            ts = [z.real for z in roots if z.real > 0 and abs(z.imag) < mp.mpf(10) ** -30 * abs(z)]
    else:
        im = lambda t: (mp.expj(-tau * t ** q) * ev(p1, ray(t)) * mp.conj(ev(p0, ray(t)))).imag
        omegas = [mp.mpf(10) ** (mp.mpf(k) / 4000 * 10 - 2) for k in range(4001)]  # 1e-2 .. 1e8
        grid = [w ** (mp.mpf(1) / q) for w in omegas]
        vals = [im(t) for t in grid]
        for a, b, fa, fb in zip(grid, grid[1:], vals, vals[1:]):
            if fa * fb < 0:
                for _ in range(200):
                    m = (a + b) / 2
                    fm = im(m)
                    if fm * fa > 0:
                        a, fa = m, fm
                    else:
                        b = m
                ts.append((a + b) / 2)
    phases = []
    for t in ts:
        l = loop(t)
        if l.real < 0 and abs(l) >= mp.mpf("1e-3"):
            phases.append({"omega": mp.nstr(t ** q, 25), "gain_margin_db": mp.nstr(-20 * mp.log10(abs(l)), 25)})
    phases.sort(key=lambda c: float(c["omega"]))
    # Ms.
    sens = lambda lw: 1 / abs(1 + loop(mp.e ** (lw / q)))  # lw = ln omega
    lws = [mp.log(10) * (mp.mpf(k) / 4000 * 12 - 3) for k in range(4001)]  # 1e-3 .. 1e9
    vals = [sens(x) for x in lws]
    best = mp.mpf(1)  # the limit as omega -> infinity
    best_w = None
    for i in range(1, len(vals) - 1):
        if vals[i] >= vals[i - 1] and vals[i] >= vals[i + 1]:
            a, b = lws[i - 1], lws[i + 1]
            r = (mp.sqrt(5) - 1) / 2
            for _ in range(120):
                c, d = b - r * (b - a), a + r * (b - a)
                if sens(c) > sens(d):
                    b = d
                else:
                    a = c
            x = (a + b) / 2
            if sens(x) > best:
                best, best_w = sens(x), mp.e ** x
    return {"controller": controller, "mu": mu, "plant": text, "delay": tau, "params": params,
            "gain_crossovers": gains, "phase_crossovers": phases, "ms": mp.nstr(best, 25),
            "omega_ms": None if best_w is None else mp.nstr(best_w, 25)}


def main():
    cases = []
    for case in CASES:
        cases.append(margins(*case))
        print(case[:3], len(cases[-1]["phase_crossovers"]), cases[-1]["ms"], file=sys.stderr)
    print(json.dumps({"generator": "tests/reference/make_margins_reference.py (60 digits)", "cases": cases}, indent=1))


if __name__ == "__main__":
    main()
