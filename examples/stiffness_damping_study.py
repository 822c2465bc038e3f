"""A design study: how strut stiffness and damping move the SAR and the rattle space (z impact).

Run:  .venv/bin/python examples/stiffness_damping_study.py   (after `cargo xtask fmu`)
Writes target/examples/stiffness_damping_study.png.

The exact solver (solver.method = 3) is exact for an input held over each step, so a coarser
communication step than the paper's 1e-5 s is fine here: the input is sampled every 5e-5 s.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import simulate_fmu

from shock import G_N, TABLE3, fmu_path, half_sine, input_signal, output_dir

STEP = 5e-5
STOP = 0.3
STIFFNESS = np.linspace(20e3, 80e3, 7)  # N/m per strut; the paper's bars: 44,000
DAMPING = [100.0, 200.0, 400.0, 800.0]  # N.s/m per strut; the paper's bars: 200

t = np.arange(0.0, STOP + STEP / 2, STEP)
signal = input_signal(t, {"z": half_sine("z", t)})
p1 = TABLE3["z"][0] * G_N
fig, (ax_sar, ax_stroke) = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
for c in DAMPING:
    sar, stroke = [], []
    for k in STIFFNESS:
        result = simulate_fmu(
            str(fmu_path("fmi2")),
            stop_time=STOP,
            output_interval=STEP,
            input=signal,
            start_values={"strut.k": k, "strut.c": c, "solver.method": 3, "solver.step": STEP},
            output=["peak.load.a.z", "peak.stroke"],
        )
        sar.append(100 * result["peak.load.a.z"][-1] / p1)
        stroke.append(1e3 * result["peak.stroke"][-1])
    ax_sar.plot(STIFFNESS / 1e3, sar, marker="o", label=f"c = {c:.0f} N·s/m")
    ax_stroke.plot(STIFFNESS / 1e3, stroke, marker="o", label=f"c = {c:.0f} N·s/m")
    print(f"c = {c:5.0f}: SAR [%] " + " ".join(f"{s:6.2f}" for s in sar))
for ax, label in ((ax_sar, "SAR vs Table 3 peak [%]"), (ax_stroke, "peak strut stroke [mm]")):
    ax.axvline(44.0, color="grey", linestyle=":", label="paper's k")
    ax.set_xlabel("strut stiffness k [kN/m]")
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    ax.legend()
fig.suptitle("z impact (Table 3, kappa = pi/4): the trade between transmitted shock and rattle space")
out = output_dir() / "stiffness_damping_study.png"
fig.savefig(out, dpi=110)
print(f"wrote {out}")
