"""Figure 6 of the paper (bifurcation diagrams against phase_fr) and the default case's
Poincare map, drawn with matplotlib from the ridechaos bindings.

    pip install ./python matplotlib
    python examples/python/figures.py          # writes figure6.png and poincare.png

Figure 6 at the paper's resolution (361 values, 300 + 200 periods each) takes a few seconds
on two cores; pass --quick for a 3-degree step.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ridechaos as rc  # noqa: E402

step = 3.0 if "--quick" in sys.argv else 1.0
coords = ["z_b", "z_c", "z_s", "zu_fl"]
units = {"z_b": "m", "z_c": "m", "z_s": "m", "zu_fl": "m"}

# Figure 6: every value from the zero state (independent mode, in parallel).
sweep = rc.bifurcation(param="phase_fr", values=(0, 360, step), coord=coords,
                       mode="independent", transient=300, periods=200)
fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
for ax, name in zip(axes.flat, coords):
    samples = sweep["samples"][name]
    ax.plot(samples["param"], samples["value"], ",k", alpha=0.5)
    ax.set_ylabel(f"{name} ({units[name]})")
for ax in axes[-1]:
    ax.set_xlabel("phase_fr (deg)")
fig.suptitle("Bifurcation diagrams against the front-rear phase delay (phase_lr = 9 deg)")
fig.tight_layout()
fig.savefig("figure6.png", dpi=150)

# The default case's Poincare map (state at t = nT), 1000 kept periods.
section = rc.poincare(transient=300, periods=1000)
verdict = rc.classify()["verdict"]
fig, ax = plt.subplots(figsize=(6, 6))
ax.plot(section["z_s"], section["z_s_dot"], ".", markersize=2)
ax.set_xlabel("z_s (m)")
ax.set_ylabel("z_s_dot (m/s)")
ax.set_title(f"Poincare map of z_s, default case: {verdict}")
fig.tight_layout()
fig.savefig("poincare.png", dpi=150)
print("wrote figure6.png and poincare.png")
