"""Shared bits of the examples: where the FMUs are, and the paper's impact pulses.

The impacts are those of Tu et al. 2025, Table 3 (accelerations in g, times in ms), as the double
half-sine of eq. 21-22: a(t) = A_j sin(pi (t - t_j-1) / (t_j - t_j-1)), A_j = kappa * p_j * g_n.
"""

import math
import os
from pathlib import Path

import numpy as np

G_N = 9.80665  # m/s2 per g

#: Table 3: direction -> (p1 [g], p2 [g], t0 [s], t1 [s], t2 [s])
TABLE3 = {
    "x": (1573.0, -344.0, 1e-3, 5e-3, 16e-3),
    "y": (1573.0, -344.0, 1e-3, 5e-3, 16e-3),
    "z": (2015.0, -1119.0, 1e-3, 5e-3, 13e-3),
}

ROOT = Path(__file__).resolve().parent.parent


def target_dir() -> Path:
    value = os.environ.get("CARGO_TARGET_DIR")
    if value:
        path = Path(value)
        return path if path.is_absolute() else ROOT / path
    return ROOT / "target"


def fmu_path(version: str = "fmi2") -> Path:
    """target/fmu/StewartBumper-<version>.fmu, written by `cargo xtask fmu`."""
    path = target_dir() / "fmu" / f"StewartBumper-{version}.fmu"
    if not path.is_file():
        raise SystemExit(f"{path} is missing: run `cargo xtask fmu` first")
    return path


def output_dir() -> Path:
    path = target_dir() / "examples"
    path.mkdir(parents=True, exist_ok=True)
    return path


def half_sine(direction: str, t: np.ndarray, kappa: float = math.pi / 4) -> np.ndarray:
    """Base acceleration [m/s2] of the Table 3 impact in `direction` at times t [s]."""
    p1, p2, t0, t1, t2 = TABLE3[direction]
    a = np.zeros_like(t)
    first = (t >= t0) & (t < t1)
    second = (t >= t1) & (t < t2)
    a[first] = kappa * p1 * G_N * np.sin(math.pi * (t[first] - t0) / (t1 - t0))
    a[second] = kappa * p2 * G_N * np.sin(math.pi * (t[second] - t1) / (t2 - t1))
    return a


def input_signal(t: np.ndarray, accelerations: dict) -> np.ndarray:
    """fmpy's `input=`: a structured array with 'time' and one column per base.a.* given."""
    names = ["time"] + [f"base.a.{axis}" for axis in accelerations]
    signal = np.zeros(len(t), dtype=[(name, np.float64) for name in names])
    signal["time"] = t
    for axis, values in accelerations.items():
        signal[f"base.a.{axis}"] = values
    return signal
