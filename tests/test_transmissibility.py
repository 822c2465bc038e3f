"""Transmissibility of steady vibration (`cargo xtask transmissibility`, docs/vibration.md).

The task computes |T(f)| from the linearization at the static pose (the FMU's directional
derivatives: H(iω) = C (iωI − A)⁻¹ B + D). Two checks independent of that path:

* the closed form of the linear model from the paper's data (runs.model_matrices, numpy): for a
  base acceleration u e^{iωt} at C, q̈ + M⁻¹C q̇ + M⁻¹K q = −E u, and the load's absolute
  acceleration −M⁻¹(K q + C q̇) gives T(ω) = M⁻¹(K + iωC) (M⁻¹K − ω² I + iω M⁻¹C)⁻¹ E;
* steady-state sine runs of the co-simulation FMU in fmpy (time stepping, nothing linearized):
  the amplitude of load.a (load.alpha) over that of the base's input, fitted over whole periods
  once the start's transient has died away.
"""

from __future__ import annotations

import csv
import json
import subprocess
import tempfile
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest

import runs
from conftest import FMUS, ROOT, fmu_dir

#: frequencies [Hz] of the sine runs: below the modes (|T| > 1), the issue's 25 Hz (isolating),
#: and well above
SINE_FREQUENCIES = (3.0, 25.0, 60.0)
#: base-input amplitude [m/s2 or rad/s2]: small, the linear model's range
AMPLITUDE = 0.5
#: run length [s]: the slowest mode (4.5 Hz, ζ 0.065) decays as e^{-t/0.54 s}; the fit uses the last
#: 1 s. Measured once: 3 s and 7 s runs give |T| equal to 1e-8 at 3 and 60 Hz, so the start's
#: transient is gone from the fitted second.
RUN_TIME = 3.0
FIT_TIME = 1.0
DT = 1e-4


@pytest.fixture(scope="module")
def result():
    """The task run on the packaged FMI 2 FMU's binary, with exact values at the sine runs'
    frequencies."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        with zipfile.ZipFile(fmu_dir() / FMUS["fmi2"][0]) as zf:
            library = zf.extract(f"binaries/{FMUS['fmi2'][1]}/StewartBumper.so", out)
        at = ",".join(str(f) for f in SINE_FREQUENCIES)
        command = ["cargo", "xtask", "transmissibility", "--out", str(out), "--library", library,
                   "--at", at, "--points", "300"]
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True)
        doc = json.loads((out / "transmissibility.json").read_text())
        with open(out / "transmissibility.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        assert (out / "transmissibility.png").stat().st_size > 10_000
    curves = {key: np.array([float(r[key]) for r in rows]) for key in rows[0]}
    return doc, curves


def closed_form(frequencies: np.ndarray, r=(0.0, 0.0, 0.0)) -> np.ndarray:
    """|T| of base.a.axis → the acceleration along that axis at the point r of the load (r from C;
    r = 0: load.a.axis), one row per frequency, columns x, y, z. At linear order the point's
    acceleration is a_C + α × r (the centripetal term is of second order)."""
    stiffness, damping, mass = runs.model_matrices()
    mi = np.linalg.inv(mass)
    e = np.eye(6)[:, :3]
    out = []
    for f in frequencies:
        w = 2 * np.pi * f
        dynamic = mi @ stiffness - w * w * np.eye(6) + 1j * w * (mi @ damping)
        t = mi @ (stiffness + 1j * w * damping) @ np.linalg.solve(dynamic, e)
        at_point = t[:3, :] + np.cross(t[3:, :].T, np.asarray(r)).T
        out.append(np.abs(np.diag(at_point)))
    return np.array(out)


def test_the_curves_are_the_linear_models_closed_form(result):
    doc, curves = result
    expected = closed_form(curves["frequency"])
    for i, axis in enumerate("xyz"):
        deviation = np.abs(curves[axis] - expected[:, i]).max() / expected[:, i].max()
        print(f"{axis}: largest deviation from the closed form {deviation:.2e} of the peak")
        assert deviation < 1e-9
    at = {row["frequency"]: row for row in doc["at"]}
    for f, row in zip(SINE_FREQUENCIES, closed_form(np.array(SINE_FREQUENCIES))):
        for i, axis in enumerate("xyz"):
            assert abs(at[f][axis] - row[i]) <= 1e-9 * row[i]


def test_the_isolation_onset_is_where_the_closed_form_crosses_one(result):
    doc, curves = result
    for axis in doc["axes"]:
        if axis["axis"] not in ("x", "y", "z"):
            continue
        i = "xyz".index(axis["axis"])
        onset = axis["isolation_onset"]
        assert onset is not None
        below, above = closed_form(np.array([onset * (1 - 1e-6), onset * (1 + 1e-6)]))[:, i]
        assert below >= 1.0 > above, (axis, below, above)
        beyond = curves["frequency"] > onset
        assert np.all(curves[axis["axis"]][beyond] < 1.0)
        # The modes are reported from A; the peak lies at one of the translational resonances.
        assert axis["peak"] > 1.0 and axis["peak"] >= curves[axis["axis"]].max()


def test_the_imu_point_is_the_closed_form_at_that_point(tmp_path):
    """With the sensor 0.1 m above and 0.05 m beside C, `imu.x|y|z` (base.a → imu.f) are the
    closed form's a_C + α × r, not load.a: the rocking the horizontal shaking causes reaches the
    sensor."""
    r = (0.05, 0.0, 0.1)
    with zipfile.ZipFile(fmu_dir() / FMUS["fmi2"][0]) as zf:
        library = zf.extract(f"binaries/{FMUS['fmi2'][1]}/StewartBumper.so", tmp_path)
    command = ["cargo", "xtask", "transmissibility", "--out", str(tmp_path), "--library", library,
               "--points", "120", "--set", f"imu.r.x={r[0]}", "--set", f"imu.r.z={r[2]}"]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True)
    with open(tmp_path / "transmissibility.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    frequency = np.array([float(row["frequency"]) for row in rows])
    expected = closed_form(frequency, r)
    at_c = closed_form(frequency)
    for i, axis in enumerate("xyz"):
        got = np.array([float(row[f"imu.{axis}"]) for row in rows])
        deviation = np.abs(got - expected[:, i]).max() / expected[:, i].max()
        print(f"imu.{axis}: deviation from the closed form at r {deviation:.2e}")
        assert deviation < 1e-9
    # The offset matters: horizontally the sensor sees the rocking mode that C does not.
    assert np.abs(expected[:, 0] - at_c[:, 0]).max() > 0.05 * at_c[:, 0].max()


def _amplitude(t: np.ndarray, y: np.ndarray, f: float) -> float:
    """The amplitude of the component of y at f, by least squares on sin and cos."""
    w = 2 * np.pi * f
    basis = np.stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)], axis=1)
    (s, c, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(s, c))


def _sine_run(f: float, inp: str, out: str) -> float:
    """|T| at f from a co-simulation run in fmpy with inp = AMPLITUDE sin(2π f t)."""
    t = np.arange(0.0, RUN_TIME + DT / 2, DT)
    signal = np.zeros(t.size, dtype=[("time", np.float64), (inp, np.float64)])
    signal["time"] = t
    signal[inp] = AMPLITUDE * np.sin(2 * np.pi * f * t)
    result = fmpy.simulate_fmu(
        str(fmu_dir() / FMUS["fmi2"][0]), fmi_type="CoSimulation", stop_time=RUN_TIME,
        output_interval=DT, input=signal, output=[out])
    time = np.asarray(result["time"])
    keep = time >= RUN_TIME - FIT_TIME - DT / 2
    # fmpy holds each input sample over the step it starts; the fundamental of that held sine
    # has the amplitude AMPLITUDE · sinc(ω dt / 2), which is what the load answers to.
    held = AMPLITUDE * np.sinc(f * DT)
    return _amplitude(time[keep], np.asarray(result[out])[keep], f) / held


@pytest.mark.parametrize("axis,inp,out", [
    ("z", "base.a.z", "load.a.z"),
    ("x", "base.a.x", "load.a.x"),
    ("rx", "base.alpha.x", "load.alpha.x"),
])
def test_steady_sine_runs_of_the_fmu_give_the_same_transmissibility(result, axis, inp, out):
    doc, _ = result
    at = {row["frequency"]: row for row in doc["at"]}
    for f in SINE_FREQUENCIES:
        measured = _sine_run(f, inp, out)
        predicted = at[f][axis]
        print(f"{axis} at {f} Hz: sine run {measured:.6f}, transmissibility {predicted:.6f}, "
              f"deviation {abs(measured - predicted) / predicted:.2e}")
        assert abs(measured - predicted) <= 2e-3 * predicted


def test_the_studys_transmissibility_outputs_agree(result):
    """bumper-study's `transmissibility.<axis>@<f>` (its own FMI 2 model-exchange linearization
    through fmpy) against the closed form, and against the task's value, at a changed strut."""
    from fmpy import extract, read_model_description

    from bumper_study import vibration

    doc, _ = result
    path = str(fmu_dir() / FMUS["fmi2"][0])
    requests = [vibration.parse(f"transmissibility.{a}@{f}") for a in ("x", "z", "rx")
                for f in SINE_FREQUENCIES]
    with tempfile.TemporaryDirectory() as tmp:
        unzipped = extract(path, unzipdir=tmp)
        md = read_model_description(path)
        values = vibration.transmissibility(unzipped, md, {}, requests)
        stiffer = vibration.transmissibility(unzipped, md, {"strut.k": 60000.0}, requests[3:6])
    at = {row["frequency"]: row for row in doc["at"]}
    for r in requests:
        assert abs(values[r.name] - at[r.frequency][r.axis]) <= 1e-12 * at[r.frequency][r.axis]
    expected = closed_form(np.array(SINE_FREQUENCIES))[:, 2]
    assert np.allclose([values[r.name] for r in requests[3:6]], expected, rtol=1e-9, atol=0)
    stiffness, damping, mass = runs.model_matrices(k=60000.0)
    mi = np.linalg.inv(mass)
    for r in requests[3:6]:
        w = 2 * np.pi * r.frequency
        dynamic = mi @ stiffness - w * w * np.eye(6) + 1j * w * (mi @ damping)
        t = (mi @ (stiffness + 1j * w * damping) @ np.linalg.solve(dynamic, np.eye(6)[:, :3]))[2, 2]
        assert abs(stiffer[r.name] - abs(t)) <= 1e-9 * abs(t)
    for bad, what in [("transmissibility.q@25", "unknown axis"),
                      ("transmissibility.z@-1", "positive"), ("transmissibility.z@x", None)]:
        if what is None:
            assert vibration.parse(bad) is None
        else:
            with pytest.raises(ValueError, match=what):
                vibration.parse(bad)
