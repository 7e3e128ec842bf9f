#!/usr/bin/env python3
"""The three observers of the paper on a user plant, notebook style: verdict, robustness
figures, the certified verdict of the sampled loop and the sampled step response at 8 kHz, side
by side.

Run: pip install ./python && python3 python/examples/compare_observers.py
"""
from typing import Any, Dict

import foadrc

# A three-term fractional plant the controller's design model (b0 / (s^mu + a0)) only
# approximates, with a small input delay.
PLANT = "1/(0.8 s^1.6 + 2 s^0.8 + 10)"
LOOP: Dict[str, Any] = {"plant": PLANT, "mu": 0.8, "b0": 1.0, "a0": 10.0, "k": 150.0, "omega_o": 400.0}

print(f"plant {PLANT}; design model b0/(s^0.8 + 10), K = 150, omega_o = 400")
print(f"{'':8s} {'verdict':9s} {'margin':>8s} {'Ms':>6s} {'PM':>7s} {'DM (ms)':>8s} {'settling':>9s} "
      f"{'8 kHz loop':>11s}")
for controller in foadrc.CONTROLLERS:
    s = foadrc.stability(controller, **LOOP)
    m = foadrc.margins(controller, **LOOP)
    step = foadrc.simulate(controller, t_end=0.1, fs=8000.0, **LOOP)
    # The sampled loop itself (simulate's controller, held plant): certified discrete Nyquist.
    sampled = foadrc.sampled_stability(controller, fs=8000.0, as_simulated=True, **LOOP)
    # Metrics are withheld where the continuous loop is unstable (the step means nothing).
    settle = (step["metrics"] or {}).get("settling_time")
    dm = m["delay_margin"]
    print(f"{controller:8s} {s.verdict:9s} {s.margin:8.4f} {m['ms']:6.3f} "
          f"{m['phase_margin_deg'] if m['phase_margin_deg'] is not None else float('nan'):7.1f} "
          f"{dm * 1e3 if dm is not None else float('nan'):8.3f} "
          f"{settle if settle is not None else float('nan'):9.4f} "
          f"{sampled['verdict']:>11s}")
# Where each loop stops being stable as the controller gain grows.
for controller in foadrc.CONTROLLERS:
    bd = foadrc.boundary(controller, vary="K", from_=1.0, to=1e5, **LOOP)
    print(f"{controller}: verdict {bd['verdict_at_from']} at K = 1, {bd['verdict_at_to']} at K = 1e5, "
          f"changes at K = {[round(c['critical'], 4) for c in bd['crossings']]}")
