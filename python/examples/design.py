#!/usr/bin/env python3
"""Choose K and omega_o for a plant known within +-50 % (b0 in [0.5, 1.5]), then check the
design at every corner the way one would sign it off: certified verdict, margins, step response.

Run: pip install ./python && python3 python/examples/design.py [--plot out.png]
(the plot needs matplotlib; without it the script prints only).
"""
import sys
from typing import Any, Dict

import numpy as np

import foadrc

PLANT: Dict[str, Any] = {"mu": 0.8, "a0": -10.0}  # an unstable fractional plant, b0 / (s^0.8 - 10)


def main() -> None:
    design = foadrc.tune("ifadrc", uncertain="b0=0.5:1.5", **PLANT)
    k, omega_o = design["K"], design["omega_o"]
    print(f"design: K = {k:.4g}, omega_o = {omega_o:.4g} rad/s "
          f"(worst {design['objective']} {design['objective_value'] * 1e3:.3f} ms, "
          f"at b0 = {design['objective_at']['b0']})")
    print("active limits:", ", ".join(design["active"]) or "none")
    b0 = np.linspace(0.5, 1.5, 11)
    # One call, element-wise over b0 (b stays at the design value 1): the certified verdicts.
    corners = foadrc.sweep("ifadrc", b0=b0, b=1.0, k=k, omega_o=omega_o, **PLANT,
                           outputs=["verdict", "margin", "ms", "phase_margin_deg", "delay_margin"])
    for i, g in enumerate(b0):
        print(f"b0 = {g:.2f}: {corners['verdict'][i]:8s} margin {corners['margin'][i]:.4f} rad, "
              f"Ms {corners['ms'][i]:.3f}, PM {corners['phase_margin_deg'][i]:.1f} deg, "
              f"DM {corners['delay_margin'][i] * 1e3:.3f} ms")
    assert (corners["verdict"] == "stable").all(), "the design must hold over the whole box"
    steps = {g: foadrc.simulate("ifadrc", b0=g, b=1.0, k=k, omega_o=omega_o, t_end=0.05, **PLANT)
             for g in (0.5, 1.0, 1.5)}
    for g, s in steps.items():
        m = s["metrics"]
        print(f"step at b0 = {g}: settling {m['settling_time'] * 1e3:.2f} ms, "
              f"overshoot {m['overshoot_percent']:.2f} %")
    if "--plot" in sys.argv:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no plot")
            return
        fig, ax = plt.subplots()
        for g, s in steps.items():
            ax.plot(s["t"] * 1e3, s["y"], label=f"b0 = {g}")
        ax.set_xlabel("t (ms)")
        ax.set_ylabel("y")
        ax.legend()
        fig.savefig(sys.argv[sys.argv.index("--plot") + 1], dpi=120)


if __name__ == "__main__":
    main()
