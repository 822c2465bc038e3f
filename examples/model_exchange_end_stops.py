"""The bumper as a model-exchange FMU in fmpy's CVode, with nonlinear kinematics and end stops.

The paper's vertical impact (Table 3) scaled to a 300 g peak drives the struts onto stops 15 mm
away. CVode integrates the FMU's 21 continuous states (the rotation vector for the orientation)
and finds each stop contact as a state event through the FMU's event indicators
`strut[i].stopGap.*`; the same run in co-simulation (RK4 at 2 µs, steps ended at each contact)
is plotted beside it. The input is a staircase (every sample an input event) because fmpy sets
a model-exchange FMU's inputs only at output points and events.

Run:  .venv/bin/python examples/model_exchange_end_stops.py   (after `cargo xtask fmu`)
Writes target/examples/model_exchange_end_stops.png and prints the contacts and peaks.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import simulate_fmu

from shock import G_N, fmu_path, half_sine, output_dir

DT = 1e-4  # s: the record's sample spacing (held between samples)
STOP = 0.06  # s
PEAK_G = 300.0
SETTINGS = {"massModel": 2, "kinematics": 2, "stop.enable": True,
            "stop.compression": 0.015, "stop.extension": 0.015}
OUTPUTS = ["load.a.z", "load.pose.z", "stop.contacts", "peak.load.a.z", "peak.stopForce"] + [
    f"strut[{i}].elongation" for i in range(1, 7)]

t = np.arange(int(round(STOP / DT)) + 1) * DT
shape = half_sine("z", t)
base = shape * PEAK_G * G_N / np.abs(shape).max()
held = np.array(list(zip(t, base)), dtype=[("time", float), ("base.a.z", float)])
staircase = [(t[0], base[0])] + [r for k in range(1, t.size) for r in ((t[k], base[k - 1]), (t[k], base[k]))]
staircase = np.array(staircase, dtype=held.dtype)

me = simulate_fmu(str(fmu_path("fmi2")), fmi_type="ModelExchange", solver="CVode",
                  relative_tolerance=1e-10, stop_time=STOP, output_interval=1e-5,
                  input=staircase, start_values=SETTINGS, output=OUTPUTS)
cs = simulate_fmu(str(fmu_path("fmi2")), fmi_type="CoSimulation", stop_time=STOP,
                  output_interval=DT, step_size=DT, input=held,
                  start_values=dict(SETTINGS, **{"solver.method": 1, "solver.step": 2e-6}),
                  output=OUTPUTS)

for label, r in (("model exchange (CVode)", me), ("co-simulation (RK4)", cs)):
    print(f"{label:>24}: {int(r['stop.contacts'][-1])} stop contacts, peak load "
          f"{r['peak.load.a.z'][-1] / G_N:.1f} g, peak stop force {r['peak.stopForce'][-1] / 1e3:.2f} kN")

fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True, constrained_layout=True)
axes[0].plot(1e3 * t, base / G_N, color="tab:red", drawstyle="steps-post")
axes[0].set_ylabel("base a_z [g]")
axes[0].set_title(f"Table 3 vertical impact scaled to {PEAK_G:.0f} g, held every {1e3 * DT:.1f} ms")
axes[1].plot(1e3 * me["time"], me["load.a.z"] / G_N, label="model exchange (CVode, rtol 1e-10)")
axes[1].plot(1e3 * cs["time"], cs["load.a.z"] / G_N, "--", label="co-simulation (RK4, 2 µs)")
axes[1].set_ylabel("load a_z [g]")
axes[1].set_title(f"load acceleration: {int(me['stop.contacts'][-1])} stop contacts found as state events")
axes[1].legend()
for i in range(1, 7):
    axes[2].plot(1e3 * me["time"], 1e3 * me[f"strut[{i}].elongation"], label=f"strut {i}")
for limit in (-15.0, 15.0):
    axes[2].axhline(limit, color="black", linestyle=":", linewidth=1)
axes[2].set_ylabel("elongation [mm]")
axes[2].set_title("strut elongations and the stops at ±15 mm (nonlinear kinematics)")
axes[2].legend(ncol=6, fontsize="small")
for ax in axes:
    ax.grid(True, alpha=0.3)
axes[-1].set_xlabel("time [ms]")
out = output_dir() / "model_exchange_end_stops.png"
fig.savefig(out, dpi=110)
print(f"wrote {out}")
