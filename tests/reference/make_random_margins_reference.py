"""Reference for tests/random_margins.rs: verdicts and margins of seeded random loops
k e^{-tau s}/(T s^alpha + 1) (230 delayed, then 40 without delay) under IADRC, FADRC and IFADRC, with exponents at hundredths and
thousandths (q = 10 ... 1000), computed in `s` with the exponents as typed
(`make_delayed_margins_reference.py`: the controller's block equations solved at each `j omega`,
the verdict by the argument principle on the interconnection determinant), no polynomial in `w`.

For each loop: the unstable-root count; every gain crossover (|L| = 1) refined at 30 digits, with
its phase margin; the phase crossovers (Im L = 0, Re L < 0, |L| >= 1e-3) found on the reference's
dense grid (at most 300), refined in doubles by Illinois false position; the first three and the
one nearest to instability (smallest |GM dB|, with every crossover within 1e-6 dB of it) refined
again at 30 digits; the first 120 crossover frequencies in doubles; the delay margin of a
stable loop.

Run: python3 tests/reference/make_random_margins_reference.py > tests/reference/random_margins_reference.json
(two processes; about ten minutes here).
"""

import json
import multiprocessing
import random
import sys
from pathlib import Path

import mpmath as mp

sys.path.insert(0, str(Path(__file__).parent))
import make_delayed_margins_reference as ref  # noqa: E402

N_LOOPS = 230
SEED = 38
# And this many delay-free loops (the margins' other path: polynomial crossings in t).
N_FREE = 40
# The reference's verdict steps along j omega until the characteristic function's leading term
# dominates; a loop whose gain decays too slowly for that below W_END rad/s is skipped (said so
# on stderr and counted in the output).
W_END = 3e4
# The first this many phase crossovers' frequencies (doubles, 10 digits) are listed, to check
# that foadrc's scan, cut after 200 roots of Im L (both signs of Re L), skips none below its cut.
LISTED = 120


def draw(rng, delayed=True):
    alpha = rng.choice([round(rng.uniform(0.3, 1.6), 2), round(rng.uniform(0.3, 1.6), 3)])
    mu = rng.choice(["0.5", "0.6", "0.7", "0.8", "0.9", "1"])
    controller = rng.choice(["iadrc", "fadrc", "ifadrc"])
    k, T = round(rng.uniform(0.5, 4.0), 2), round(rng.uniform(0.5, 8.0), 2)
    b = round(k / T * rng.uniform(0.7, 1.4), 4)
    omega_o = round(10 ** rng.uniform(-0.5, 1.0), 3)
    K = round(omega_o * rng.uniform(0.05, 1.0), 3)
    tau = round(rng.uniform(0.02, 1.5), 3) if delayed else 0.0
    return controller, mu, alpha, k, T, b, K, omega_o, tau


def illinois(f, a, b, fa, fb):
    """A sign change of f on [a, b] in doubles, to a relative bracket of 1e-15."""
    side = 0
    for _ in range(200):
        if b - a <= 1e-15 * b:
            break
        m = (a * fb - b * fa) / (fb - fa)
        if not (a < m < b):
            m = 0.5 * (a + b)
        fm = f(m)
        if fm == 0:
            return m
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = m, fm
            if side == 1:
                fa *= 0.5
            side = 1
    return 0.5 * (a + b)


def gm_db(loop, w):
    return -20 * mp.log10(abs(loop.gain(w)))


def margins(loop):
    pts, complete = ref.grid(loop)
    vals = [loop.gain(w, ref.FAST) for w in pts]
    gains, brackets = [], []
    for (w1, l1), (w2, l2) in zip(zip(pts, vals), zip(pts[1:], vals[1:])):
        if (abs(l1) - 1) * (abs(l2) - 1) < 0:
            gains.append(ref.refine(lambda x: mp.log(abs(loop.gain(x))), w1, w2))
        if l1.imag * l2.imag < 0 and (l1.real < 0 or l2.real < 0):
            brackets.append((w1, w2, l1.imag, l2.imag))
    phases = []  # (omega in doubles, bracket)
    for w1, w2, g1, g2 in brackets:
        w = illinois(lambda x: loop.gain(x, ref.FAST).imag, w1, w2, g1, g2)
        lw = loop.gain(w, ref.FAST)
        if lw.real < 0 and abs(lw) >= 1e-3:
            phases.append((w, (w1, w2), -20 * mp.log10(abs(lw))))
    exact = {}
    if phases:
        nearest = min(abs(p[2]) for p in phases)
        chosen = set(range(min(3, len(phases))))
        chosen |= {i for i, p in enumerate(phases) if abs(p[2]) - nearest <= 1e-6}
        for i in sorted(chosen):
            w1, w2 = phases[i][1]
            w = ref.refine(lambda x: loop.gain(x).imag, w1, w2)
            exact[i] = (w, gm_db(loop, w))
    gc = []
    for w in gains:
        a = mp.arg(loop.gain(w))
        pm = 180 + mp.degrees(a)
        if pm > 180:
            pm -= 360
        pmp = (mp.pi + a) % (2 * mp.pi)
        gc.append({"omega": w, "pm": pm, "dm": (pmp if pmp > 0 else 2 * mp.pi) / w})
    return gc, phases, exact, complete


def one(args):
    i, (controller, mu, alpha, k, T, b, K, omega_o, tau) = args
    loop = ref.Loop(controller, mu, alpha, ref.params(b, K, omega_o), tau,
                    plant=ref.first_order(alpha, k, T))
    try:
        count = ref.verdict(loop, w_end=W_END)
    except RuntimeError as e:
        return i, None, f"skipped ({e})"
    gc, phases, exact, complete = margins(loop)
    s = lambda x: mp.nstr(x, 20)  # noqa: E731
    pm = min(gc, key=lambda c: abs(c["pm"])) if gc else None
    nearest = min(exact.items(), key=lambda e: abs(e[1][1])) if exact else None
    case = {
        "controller": controller, "mu": mu, "alpha": alpha, "k": k, "T": T, "b": b, "K": K,
        "omega_o": omega_o, "delay": tau, "unstable_count": count,
        "gain_crossovers": [{"omega": s(c["omega"]), "phase_margin_deg": s(c["pm"])} for c in gc],
        "phase_crossovers_complete": complete,
        "phase_crossover_count": len(phases),
        "phase_crossover_omegas": [float(f"{p[0]:.10g}") for p in phases[:LISTED]],
        "phase_crossovers": [{"index": j, "omega": s(w), "gain_margin_db": s(g)}
                             for j, (w, g) in sorted(exact.items())],
        "phase_margin_deg": s(pm["pm"]) if pm else None,
        "wgc": s(pm["omega"]) if pm else None,
        "gain_margin_db": s(nearest[1][1]) if nearest else None,
        "wpc": s(nearest[1][0]) if nearest else None,
        "delay_margin": s(min(c["dm"] for c in gc)) if (gc and count == 0) else None,
    }
    return i, case, f"count {count}, PM {case['phase_margin_deg']}, GM {case['gain_margin_db']}"


def main():
    rng = random.Random(SEED)
    loops = [(i, draw(rng)) for i in range(N_LOOPS)]
    loops += [(N_LOOPS + i, draw(rng, delayed=False)) for i in range(N_FREE)]
    out, skipped = [], 0
    with multiprocessing.Pool(2) as pool:
        for i, case, text in pool.imap(one, loops):
            print(f"loop {i}: {text}", file=sys.stderr, flush=True)
            if case is None:
                skipped += 1
            else:
                out.append(case)
    json.dump({"generator": "tests/reference/make_random_margins_reference.py", "seed": SEED,
               "digits": 30, "drawn": N_LOOPS + N_FREE, "skipped": skipped, "cases": out},
              sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
