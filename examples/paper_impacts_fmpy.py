"""The paper's three impacts (Table 3) through the bumper FMU in fmpy, plotted like its Figures 9-11.

Run:  .venv/bin/python examples/paper_impacts_fmpy.py   (after `cargo xtask fmu`)
Writes target/examples/paper_impacts.png and prints the SAR of each direction.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import simulate_fmu

from shock import G_N, TABLE3, fmu_path, half_sine, input_signal, output_dir

STEP = 1e-5  # s: communication step = the FMU's internal step (solver.step)
STOP = 0.3  # s

t = np.arange(0.0, STOP + STEP / 2, STEP)
fig, axes = plt.subplots(3, 2, figsize=(11, 9), constrained_layout=True)
print(f"{'direction':>9} {'peak load [g]':>14} {'SAR vs p1 [%]':>14} {'sar output [%]':>15} {'stroke [mm]':>12}")
for row, axis in enumerate("xyz"):
    base = half_sine(axis, t)
    result = simulate_fmu(
        str(fmu_path("fmi2")),
        stop_time=STOP,
        output_interval=STEP,
        input=input_signal(t, {axis: base}),
        output=[f"load.a.{axis}", f"peak.load.a.{axis}", f"sar.{axis}", "peak.stroke"],
    )
    p1 = TABLE3[axis][0]
    peak = result[f"peak.load.a.{axis}"][-1]
    print(
        f"{axis:>9} {peak / G_N:14.2f} {100 * peak / (p1 * G_N):14.3f} "
        f"{100 * result[f'sar.{axis}'][-1]:15.3f} {1e3 * result['peak.stroke'][-1]:12.1f}"
    )
    ax_in, ax_out = axes[row]
    ax_in.plot(1e3 * t, base / G_N, color="tab:red")
    ax_in.set_xlim(0, 20)
    ax_in.set_ylabel(f"base a_{axis} [g]")
    ax_in.set_title(f"{axis}: impact (Table 3, half-sines, kappa = pi/4)")
    ax_out.plot(1e3 * result["time"], result[f"load.a.{axis}"] / G_N, color="tab:blue")
    ax_out.set_ylabel(f"load a_{axis} [g]")
    ax_out.set_title(f"{axis}: load acceleration, peak {peak / G_N:.1f} g")
    for ax in (ax_in, ax_out):
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("time [ms]")
out = output_dir() / "paper_impacts.png"
fig.savefig(out, dpi=110)
print(f"wrote {out}")
