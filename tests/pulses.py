"""The paper's impacts as base-acceleration records, written once for every simulation test.

Tu et al. 2025 (J. Mar. Sci. Eng. 13(6), 1007), §3.2.1, eq. 21-22, restated in docs/model.md §5: each
measured triangle-shaped impact curve of Table 3 is replaced by a double half-sine

    a(t) = 0                                   t < t0
         = A1 sin(pi (t - t0) / (t1 - t0))     t0 <= t < t1
         = A2 sin(pi (t - t1) / (t2 - t1))     t1 <= t < t2
         = 0                                   t >= t2,        A_j = kappa p_j g_n

with kappa = pi/4 (the paper's equivalence: same velocity change as the triangle) by default and
kappa = 1 (half-sine peak = triangle peak) selectable.

Table 3 of the paper (decoded in docs/model.md §1; accelerations in g, times in ms):

    direction           p1      p2      t0   t1   t2
    vertical (z)        2015    -1119   1    5    13
    horizontal (x, y)   1573    -344    1    5    16

Table 4 (docs/model.md §1): theory peak load acceleration 30.85 g (x), 30.90 g (y), 191.7 g (z); experiment
SAR 2.21 % (x), 2.21 % (y), 8.23 % (z), SAR = peak |load acceleration| / p1 (the triangle peak).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: standard gravity [m/s2] (docs/model.md §1)
G_N = 9.80665

#: the paper's equivalence of a half-sine with the measured triangle (docs/model.md §5)
KAPPA_PAPER = math.pi / 4

AXES = ("x", "y", "z")


@dataclass(frozen=True)
class Impact:
    """One row of Table 3: triangle peaks p1, p2 [g] and times t0, t1, t2 [s]."""

    p1: float
    p2: float
    t0: float
    t1: float
    t2: float


#: Table 3, vertical impact (z)
TABLE3_VERTICAL = Impact(p1=2015.0, p2=-1119.0, t0=1e-3, t1=5e-3, t2=13e-3)
#: Table 3, horizontal impact (x or y)
TABLE3_HORIZONTAL = Impact(p1=1573.0, p2=-344.0, t0=1e-3, t1=5e-3, t2=16e-3)

#: Table 3 impact per axis
TABLE3 = {"x": TABLE3_HORIZONTAL, "y": TABLE3_HORIZONTAL, "z": TABLE3_VERTICAL}

#: Table 4, theory: peak |load acceleration| [g]
TABLE4_THEORY_PEAK_G = {"x": 30.85, "y": 30.90, "z": 191.7}
#: Table 4, theory SAR [1]
TABLE4_THEORY_SAR = {"x": 0.0196, "y": 0.0196, "z": 0.0951}
#: Table 4, experiment SAR [1]
TABLE4_EXPERIMENT_SAR = {"x": 0.0221, "y": 0.0221, "z": 0.0823}
#: the paper's bound on |theory - experiment| of SAR: 1.28 percentage points
TABLE4_SAR_BOUND = 0.0128

#: sample spacing of the records [s] = the communication step of the simulations
DT = 1e-5
#: end of the simulations [s] (the paper's runs; the FMUs' own DefaultExperiment stops at 0.2 s, a
#: whole number of 1e-5 s steps in floating point, which 0.3 s is not)
STOP_TIME = 0.3


def double_half_sine(t: np.ndarray, impact: Impact, kappa: float = KAPPA_PAPER) -> np.ndarray:
    """a(t) [m/s2] of docs/model.md §5 (eq. 21-22) for one Table 3 impact."""
    t = np.asarray(t, dtype=float)
    a1 = kappa * impact.p1 * G_N
    a2 = kappa * impact.p2 * G_N
    first = (t >= impact.t0) & (t < impact.t1)
    second = (t >= impact.t1) & (t < impact.t2)
    a = np.zeros_like(t)
    a[first] = a1 * np.sin(math.pi * (t[first] - impact.t0) / (impact.t1 - impact.t0))
    a[second] = a2 * np.sin(math.pi * (t[second] - impact.t1) / (impact.t2 - impact.t1))
    return a


def sample_times(stop_time: float = STOP_TIME, dt: float = DT) -> np.ndarray:
    """0, dt, 2 dt, ... stop_time, computed as i * dt: the same floating-point numbers as fmpy's
    communication points (start_time + n * output_interval), so that its linear interpolation of
    the input lands exactly on the samples."""
    n = int(round(stop_time / dt))
    return np.arange(n + 1, dtype=float) * dt


def record(axis: str, kappa: float = KAPPA_PAPER, stop_time: float = STOP_TIME, dt: float = DT) -> np.ndarray:
    """The Table 3 impact on `axis` as fmpy's `input=`: a structured array with the columns
    'time', 'base.a.x', 'base.a.y', 'base.a.z' [s, m/s2], one row every `dt`."""
    if axis not in AXES:
        raise ValueError(f"axis {axis!r} is not one of {AXES}")
    t = sample_times(stop_time, dt)
    rows = np.zeros(t.size, dtype=[("time", float)] + [(f"base.a.{a}", float) for a in AXES])
    rows["time"] = t
    rows[f"base.a.{axis}"] = double_half_sine(t, TABLE3[axis], kappa)
    return rows


def write_csv(rows: np.ndarray, path: Path) -> Path:
    """Writes a record as the CSV that `cargo xtask simulate --input` reads (time, base.a.x|y|z),
    every number in its shortest round-trip form, so that the core sees the very same doubles."""
    names = ["time", "base.a.x", "base.a.y", "base.a.z"]
    lines = [",".join(names)]
    for row in rows:
        lines.append(",".join(repr(float(row[n])) for n in names))
    path.write_text("\n".join(lines) + "\n")
    return path
