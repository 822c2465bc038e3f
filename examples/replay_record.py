"""Replay a recorded base acceleration from a CSV file through the bumper FMU in fmpy.

Run:  .venv/bin/python examples/replay_record.py [record.csv]   (after `cargo xtask fmu`)
The CSV holds `time [s], a_x, a_y, a_z [m/s2]` per row ('#' comments and a header line allowed);
the default is examples/data/synthetic_vertical_shock.csv (synthetic, in the shape of the paper's
vertical impact). fmpy interpolates the record linearly and holds each value over a communication
step. Writes target/examples/replay_record.png.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import simulate_fmu

from shock import G_N, fmu_path, input_signal, output_dir

STEP = 1e-5
STOP = 0.3

record_path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "data" / "synthetic_vertical_shock.csv"


def is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


rows = [line for line in record_path.read_text().splitlines() if line.strip() and not line.startswith("#")]
if not is_number(rows[0].split(",")[0]):
    rows = rows[1:]  # header line
record = np.array([[float(v) for v in row.split(",")[:4]] for row in rows])
t_record = record[:, 0]
# Extend with zeros to the end of the run: the base is at rest after the record.
t = np.concatenate([t_record, [t_record[-1] + STEP, STOP]])
columns = {axis: np.concatenate([record[:, 1 + i], [0.0, 0.0]]) for i, axis in enumerate("xyz")}
result = simulate_fmu(
    str(fmu_path("fmi2")),
    stop_time=STOP,
    output_interval=STEP,
    input=input_signal(t, columns),
    output=["load.a.z", "peak.load.a.z", "peak.base.a.z", "sar.z", "peak.stroke", "validity.exceeded"],
)
print(f"record: {record_path} ({len(t_record)} samples up to {1e3 * t_record[-1]:.1f} ms)")
print(f"peak base {result['peak.base.a.z'][-1] / G_N:.1f} g, peak load {result['peak.load.a.z'][-1] / G_N:.1f} g, "
      f"SAR {100 * result['sar.z'][-1]:.2f} %, peak stroke {1e3 * result['peak.stroke'][-1]:.1f} mm, "
      f"small-motion limit exceeded: {bool(result['validity.exceeded'][-1])}")
fig, (ax_in, ax_out) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
ax_in.plot(1e3 * t_record, record[:, 3] / G_N, color="tab:red")
ax_in.set_xlim(0, 1e3 * t_record[-1])
ax_in.set_title("recorded base acceleration (z)")
ax_in.set_ylabel("base a_z [g]")
ax_out.plot(1e3 * result["time"], result["load.a.z"] / G_N, color="tab:blue")
ax_out.set_title(f"load acceleration, SAR {100 * result['sar.z'][-1]:.2f} %")
ax_out.set_ylabel("load a_z [g]")
for ax in (ax_in, ax_out):
    ax.set_xlabel("time [ms]")
    ax.grid(True, alpha=0.3)
out = output_dir() / "replay_record.png"
fig.savefig(out, dpi=110)
print(f"wrote {out}")
