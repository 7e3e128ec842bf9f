#!/usr/bin/env python3
"""Independent 30-digit reference for the margins and verdicts of delayed loops at large q.

Nothing here goes through a polynomial in w = s^(1/q): every quantity is computed in s on the
principal sheet with the typed (real) exponents, so the reference costs the same at q = 10 and
q = 200 and shares no code path with foadrc's w-route.

The loop, typed again from the block equations (paper eq. 5-10; unknowns y, u, u0, z1, z2 and,
for IFADRC, q_hat), with d = s for IADRC/IFADRC and d = s^mu for FADRC:

    plant     D(s) y = e^{-s tau} N(s) u
    law       u0 = -K z1                        (v = 0)
    input     b u = u0 - z2 [- q_hat]
    observer  d z1 = z2 + beta1 (y - z1) + b u [+ q_hat]
              d z2 = beta2 (y - z1)
    IFESO     q_hat = (s - s^mu) z1

- Loop gain at the plant input: with y = 1 the controller rows are solved for u (mpmath LU at
  30 digits), H = -u, L = e^{-j omega tau} N/D H at s = j omega, (j omega)^e = omega^e e^{j pi e/2}.
- Gain crossovers: sign changes of log|L| on a dense grid (50 points per decade below 1 rad/s,
  then steps of max(0.05, omega/200) rad/s, at most pi/(20 tau)), each refined by the secant/bisection solver to 25 digits; phase margin
  180 + arg L in (-180, 180], delay margin PM'/omega with PM' in (0, 2 pi].
- Phase crossovers: sign changes of Im L on the same grid where Re L < 0 and |L| >= 1e-3, refined
  the same way; gain margin -20 log10 |L|. The grid runs until |L| < 5e-4 at 200 points in a row,
  or stops after 300 phase crossovers (`phase_crossovers_complete` false: with a delay they repeat
  every 2 pi / tau while |L| decays slowly). The scans run in complex doubles, every root is
  refined at 30 digits.
- Verdict: the argument principle in s on the characteristic function f(s) = det M(s) of the whole
  interconnection matrix: Z = (n_s pi - 2 Delta_up) / (2 pi), Delta_up the change of arg f along
  j omega, omega from 1e-12 to where f is within 1 % of its leading term (relative steps of at
  most 5 %, absolute ones of at most pi/(8 tau), halved until each turns arg f by less than
  0.3 rad), n_s the degree of f in s (measured as the slope of log|f| at
  omega = 1e5000..1e10000, 60 digits, where the next terms are below 1e-20).

Run:  python3 tests/reference/make_delayed_margins_reference.py > tests/reference/delayed_margins_reference.json
Needs: mpmath only. Takes about a minute.
"""
import json
import sys

import cmath

import mpmath as mp

mp.mp.dps = 30

# (name, controller, mu, plant numerator terms, denominator terms, params, delay); terms are
# (coefficient, exponent) as foadrc reads them from `--plant` with `--set`.
IDENT = {"k": 2.0, "T": 5.0}


def first_order(alpha, k=2.0, T=5.0):
    return [(k, 0.0)], [(T, alpha), (1.0, 0.0)]


def params(b, K, omega_o):
    return {"b": b, "K": K, "omega_o": omega_o}


CASES = [
    # The rows of the table: k/(T s^alpha + 1), k = 2, T = 5, tau = 0.4, IFADRC K = 1,
    # omega_o = 0.5, b = k/T = 0.4 (the plant's high-frequency gain).
    ("q10", "ifadrc", "0.9", 0.7, params(0.4, 1.0, 0.5), 0.4),
    ("q20", "ifadrc", "0.9", 0.75, params(0.4, 1.0, 0.5), 0.4),
    ("q50", "ifadrc", "0.9", 0.72, params(0.4, 1.0, 0.5), 0.4),
    ("q100_mu1", "ifadrc", "1", 0.73, params(0.4, 1.0, 0.5), 0.4),
    ("q100", "ifadrc", "0.9", 0.73, params(0.4, 1.0, 0.5), 0.4),
    ("q200", "ifadrc", "0.9", 0.735, params(0.4, 1.0, 0.5), 0.4),
    # Other observers and scales.
    ("iadrc_q50", "iadrc", "0.8", 0.62, params(0.4, 2.0, 1.0), 0.2),
    ("fadrc_q100", "fadrc", "0.73", 0.73, params(0.4, 1.5, 2.0), 0.1),
    ("ifadrc_q200_fast", "ifadrc", "0.7", 0.705, params(0.4, 4.0, 8.0), 0.05),
    # Past the critical delay (3.76 s for the q50 row): unstable.
    ("q50_unstable", "ifadrc", "0.9", 0.72, params(0.4, 1.0, 0.5), 4.0),
]


class Backend:
    """Arithmetic for one precision: mpmath at 30 digits (refinement, asymptotes) or Python's
    complex doubles (the dense scans, ~100x faster)."""

    def __init__(self, exact):
        self.exact = exact
        self.pi = mp.pi if exact else cmath.pi

    def num(self, x):
        return mp.mpf(x) if self.exact else float(x)

    def expj(self, x):
        return mp.expj(x) if self.exact else cmath.exp(1j * x)

    def jpow(self, omega, e):
        """(j omega)^e on the principal branch."""
        if self.exact:
            return mp.power(omega, e) * mp.expj(mp.pi * e / 2)
        return float(omega) ** e * cmath.exp(1j * cmath.pi * e / 2)

    def poly(self, terms, omega):
        return sum(self.num(c) * self.jpow(omega, self.num(e)) for c, e in terms)


EXACT, FAST = Backend(True), Backend(False)


def jpow(omega, e):
    return EXACT.jpow(omega, e)


def eliminate(rows, rhs=None):
    """Gaussian elimination with partial pivoting: the determinant, or the solution for rhs."""
    a = [list(r) for r in rows]
    n = len(a)
    x = list(rhs) if rhs is not None else None
    det = 1
    for c in range(n):
        p = max(range(c, n), key=lambda i: abs(a[i][c]))
        if p != c:
            a[c], a[p] = a[p], a[c]
            det = -det
            if x is not None:
                x[c], x[p] = x[p], x[c]
        det *= a[c][c]
        for i in range(c + 1, n):
            m = a[i][c] / a[c][c]
            if m != 0:
                for j in range(c, n):
                    a[i][j] -= m * a[c][j]
                if x is not None:
                    x[i] -= m * x[c]
    if x is None:
        return det
    for i in reversed(range(n)):
        x[i] = (x[i] - sum(a[i][j] * x[j] for j in range(i + 1, n))) / a[i][i]
    return x


def matrix(be, controller, mu, prm, omega, num, den, tau):
    """The interconnection matrix at s = j omega (unknowns y, u, u0, z1, z2[, q_hat])."""
    s = 1j * be.num(omega) if not be.exact else mp.mpc(0, omega)
    r = be.jpow(omega, mu)
    d = r if controller == "fadrc" else s
    b, K = be.num(prm["b"]), be.num(prm["K"])
    b1, b2 = 2 * be.num(prm["omega_o"]), be.num(prm["omega_o"]) ** 2
    rows = [
        [be.poly(den, omega), -be.poly(num, omega) * be.expj(-omega * tau), 0, 0, 0],
        [0, 0, 1, K, 0],
        [0, b, -1, 0, 1],
        [-b1, -b, 0, d + b1, -1],
        [-b2, 0, 0, b2, d],
    ]
    if controller == "ifadrc":
        rows = [row + [0] for row in rows]
        rows[2][5] = 1
        rows[3][5] = -1
        rows.append([0, 0, 0, -(s - r), 0, 1])
    return rows


class Loop:
    def __init__(self, controller, mu, alpha, prm, tau, plant=None):
        """`plant`: (numerator terms, denominator terms); default k/(T s^alpha + 1)."""
        self.controller, self.mu = controller, mp.mpf(mu)
        self.num, self.den = plant if plant is not None else first_order(alpha)
        self.prm, self.tau = prm, mp.mpf(tau)

    def _matrix(self, be, omega):
        mu = self.mu if be.exact else float(self.mu)
        tau = self.tau if be.exact else float(self.tau)
        return matrix(be, self.controller, mu, self.prm, omega, self.num, self.den, tau)

    def gain(self, omega, be=EXACT):
        """L(j omega) = -G u with y = 1 (the controller rows solved for u)."""
        m = self._matrix(be, omega)[1:]
        rhs = [-row[0] for row in m]  # y = 1 moved to the right-hand side
        u = eliminate([row[1:] for row in m], rhs)[0]
        tau = self.tau if be.exact else float(self.tau)
        g = be.expj(-omega * tau) * be.poly(self.num, omega) / be.poly(self.den, omega)
        return -g * u

    def characteristic(self, omega, be=EXACT):
        return eliminate(self._matrix(be, omega))


def step_cap(loop):
    """The largest step above 1 rad/s: a twentieth of the spacing pi/tau of Im L's zeros."""
    return float(mp.pi / loop.tau / 20) if loop.tau > 0 else float("inf")


MAX_PHASE_CROSSOVERS = 300


def grid(loop):
    """1e-8..1 rad/s logarithmically (50 per decade), then steps of max(0.05, omega/200) rad/s
    capped at pi/(20 tau), until |L| < 5e-4 at 200 points in a row or past the
    MAX_PHASE_CROSSOVERS-th sign change of Im L with Re L < 0 (in doubles). Returns the points
    and whether the scan reached its end (False: stopped at the crossover count)."""
    pts = [10.0 ** (k / 50 - 8) for k in range(400)]
    w, quiet, crossings, last = 1.0, 0, 0, None
    while quiet < 200:
        pts.append(w)
        lw = loop.gain(w, FAST)
        quiet = quiet + 1 if abs(lw) < 5e-4 else 0
        if last is not None and last.imag * lw.imag < 0 and (lw.real < 0 or last.real < 0):
            crossings += 1
            if crossings > MAX_PHASE_CROSSOVERS:
                return pts, False
        last = lw
        w = w + min(step_cap(loop), max(0.05, w / 200))
    return pts, True


def refine(f, a, b):
    return mp.findroot(f, (a, b), solver="anderson", tol=mp.mpf(10) ** -26)


def margins(loop):
    pts, complete = grid(loop)
    vals = [loop.gain(w, FAST) for w in pts]
    gains, phases = [], []
    for (w1, l1), (w2, l2) in zip(zip(pts, vals), zip(pts[1:], vals[1:])):
        if (abs(l1) - 1) * (abs(l2) - 1) < 0:
            w = refine(lambda x: mp.log(abs(loop.gain(x))), w1, w2)
            gains.append(w)
        if l1.imag * l2.imag < 0 and (l1.real < 0 or l2.real < 0):
            w = refine(lambda x: loop.gain(x).imag, w1, w2)
            lw = loop.gain(w)
            if lw.real < 0 and abs(lw) >= mp.mpf("1e-3"):
                phases.append((w, -20 * mp.log10(abs(lw))))
    gc = []
    for w in gains:
        a = mp.arg(loop.gain(w))
        pm = 180 + mp.degrees(a)
        if pm > 180:
            pm -= 360
        pmp = (mp.pi + a) % (2 * mp.pi)
        gc.append({"omega": w, "pm": pm, "dm": (pmp if pmp > 0 else 2 * mp.pi) / w})
    return gc, phases, complete


def verdict(loop, be=FAST, w_end=1e7):
    """Right-half-plane roots of the characteristic function by the argument principle in s
    (the scan in `be`: doubles, or EXACT for loops whose numbers leave the range of doubles)."""
    f = loop.characteristic
    with mp.workdps(60):
        r1, r2 = mp.mpf(10) ** 5000, mp.mpf(10) ** 10000
        n_s = (mp.log(abs(f(r2))) - mp.log(abs(f(r1)))) / (mp.log(r2) - mp.log(r1))
        lead = f(r2) / jpow(r2, n_s)
    n_s = mp.mpf(n_s)
    conv = (lambda x: x) if be.exact else complex
    w = be.num("1e-12") if be.exact else 1e-12
    total = 0
    h = 0.01
    fw = conv(f(w, be))
    lead, n_f = conv(lead), (n_s if be.exact else float(n_s))
    while True:
        w2 = min(w * (1 + h), w + 2.5 * step_cap(loop))
        f2 = f(w2, be)
        turn = float(mp.arg(f2 / fw)) if be.exact else cmath.phase(f2 / fw)
        if abs(turn) > 0.3 and h > 1e-12:
            h /= 2
            continue
        total += turn
        w, fw = w2, f2
        h = min(h * 2, 0.05)
        asym = lead * be.jpow(w, n_f)
        if w > 10 and abs(fw / asym - 1) < 0.2:
            break
        if w > w_end:
            raise RuntimeError("the leading term never dominates")
    total += float(mp.arg(lead * be.expj(n_f * be.pi / 2) / fw))
    z = (float(n_f) * cmath.pi - 2 * total) / (2 * cmath.pi)
    # The closure from the last point to infinity is within asin(0.2) of the true turn, so the
    # count is within 0.2/pi of an integer; counts are integers 1 apart.
    if abs(z - round(z)) > 0.1:
        raise RuntimeError(f"non-integer count {z}")
    return int(round(z))


def main():
    out = []
    for name, controller, mu, alpha, prm, tau in CASES:
        loop = Loop(controller, mu, alpha, prm, tau)
        count = verdict(loop)
        gc, pc, complete = margins(loop)
        stable = count == 0
        pm = min(gc, key=lambda c: abs(c["pm"])) if gc else None
        gm = min(pc, key=lambda c: abs(c[1])) if pc else None
        case = {
            "name": name, "controller": controller, "mu": mu,
            "plant": f"k/(T*s^{alpha} + 1)", "k": IDENT["k"], "T": IDENT["T"],
            "b": prm["b"], "K": prm["K"], "omega_o": prm["omega_o"], "delay": tau,
            "unstable_count": count, "verdict": "stable" if stable else "unstable",
            "gain_crossovers": [{"omega": mp.nstr(c["omega"], 20), "phase_margin_deg": mp.nstr(c["pm"], 20)} for c in gc],
            "phase_crossovers_complete": complete,
            "phase_crossovers": [{"omega": mp.nstr(w, 20), "gain_margin_db": mp.nstr(g, 20)} for w, g in pc],
            "phase_margin_deg": mp.nstr(pm["pm"], 20) if pm else None,
            "wgc": mp.nstr(pm["omega"], 20) if pm else None,
            "gain_margin_db": mp.nstr(gm[1], 20) if gm else None,
            "wpc": mp.nstr(gm[0], 20) if gm else None,
            "delay_margin": mp.nstr(min(c["dm"] for c in gc), 20) if (gc and stable) else None,
        }
        print(f"{name}: {case['verdict']} ({count}), PM {case['phase_margin_deg']}, GM {case['gain_margin_db']} at {case['wpc']}, "
              f"{len(pc)} phase crossovers", file=sys.stderr)
        out.append(case)
    # The gain margin over tune's small box around the q50 row (K = 1, omega_o = 0.5): a 3 x 3
    # grid, for `tune --min-gain-margin` (tests/margins_large_q.rs).
    box = []
    for K in (0.999, 1.0, 1.001):
        for omega_o in (0.4999, 0.5, 0.5001):
            loop = Loop("ifadrc", "0.9", 0.72, params(0.4, K, omega_o), 0.4)
            _, pc, _ = margins(loop)
            gm = min(pc, key=lambda c: abs(c[1]))
            box.append({"K": K, "omega_o": omega_o, "gain_margin_db": mp.nstr(gm[1], 20)})
            print(f"tune box K = {K}, omega_o = {omega_o}: GM {box[-1]['gain_margin_db']}", file=sys.stderr)
    json.dump({"generator": "tests/reference/make_delayed_margins_reference.py", "digits": 30,
               "cases": out, "tune_box": box}, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
