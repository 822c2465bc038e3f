"""The bumper as a model-exchange FMU, its linearization, and the complete C API.

* fmpy 0.3.32 simulates both FMUs as model exchange with CVode (relative tolerance 1e-10) on
  the three Table 3 impacts. fmpy sets an ME model's inputs at output points and input events
  only, never inside CVode's right-hand side, so the record is given as a staircase (every
  sample an input event: two rows at each sample time) and the answer is compared with the
  exact solution for the input held between samples: an independent numpy reference, the exact
  zero-order-hold discretisation of the linear model of docs/model.md §2–§4 built here from the paper's
  data (runs.model_matrices). Load acceleration and pose must agree within 1e-6 of their peaks.
* `cargo xtask linearize` writes A, B, C, D from the FMU's directional derivatives; A equals the
  numpy model's [0 I; -M^-1 K, -M^-1 C] and B its [0; -I] columns for the linear base inputs;
  the eigenvalues of A give the FMU's mode[i].frequency and mode[i].damping.
* Every function declared in fmpy's fmi2Functions.h / fmi3Functions.h is exported (nm -D).
"""

from __future__ import annotations

import functools
import json
import re
import subprocess
import tempfile
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest

import pulses
import runs
from conftest import FMUS, ROOT, fmu_dir

#: the pose variables and their positions in the state vector
POSE = [f"load.pose.{a}" for a in pulses.AXES] + [f"load.pose.r{a}" for a in pulses.AXES]
#: the tolerance, relative to the peak of each quantity
RELATIVE = 1e-6
#: the output spacing of the ME runs (the exact reference is on the record's 1e-5 s grid)
OUTPUT_INTERVAL = 1e-4


def staircase(axis: str) -> np.ndarray:
    """The Table 3 record on `axis` as steps: at each sample time while the impact lasts, a row
    with the previous sample's value and one with the new value (an input event), so that fmpy
    holds each sample until the next, exactly; a last row with zero at the stop time."""
    record = pulses.record(axis)
    impact = pulses.TABLE3[axis]
    last = int(round(impact.t2 / pulses.DT)) + 2
    names = record.dtype.names
    rows = []
    for i in range(last + 1):
        if i > 0:
            rows.append(tuple([record["time"][i]] + [record[n][i - 1] for n in names[1:]]))
        rows.append(tuple(record[i]))
    rows.append(tuple([pulses.STOP_TIME] + [0.0] * (len(names) - 1)))
    return np.array(rows, dtype=record.dtype)


def exact_held_states(axis: str) -> tuple[np.ndarray, np.ndarray]:
    """(load.a.x|y|z, the pose) at every sample time of the held record (runs.exact_held_states)."""
    load_a, x = runs.exact_held_states(axis)
    return load_a, x[:, :6]


@functools.lru_cache(maxsize=None)
def me_run(tag: str, axis: str):
    return fmpy.simulate_fmu(
        str(fmu_dir() / FMUS[tag][0]),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        stop_time=pulses.STOP_TIME,
        output_interval=OUTPUT_INTERVAL,
        input=staircase(axis),
        output=[f"load.a.{a}" for a in pulses.AXES] + POSE + [f"peak.load.a.{axis}"],
    )


@pytest.mark.parametrize("tag", ["fmi2", "fmi3"])
@pytest.mark.parametrize("axis", pulses.AXES)
def test_model_exchange_with_cvode_equals_the_exact_held_solution(tag, axis):
    result = me_run(tag, axis)
    k = np.rint(result["time"] / pulses.DT).astype(int)
    assert np.allclose(k * pulses.DT, result["time"], rtol=0, atol=1e-9), "rows off the grid"
    assert k[-1] == round(pulses.STOP_TIME / pulses.DT)
    ref_a, ref_pose = exact_held_states(axis)
    load_a = np.stack([result[f"load.a.{a}"] for a in pulses.AXES], axis=1)
    pose = np.stack([result[name] for name in POSE], axis=1)
    for label, got, ref in [("load.a", load_a, ref_a[k]), ("pose", pose, ref_pose[k])]:
        peak = np.abs(ref).max()
        deviation = np.abs(got - ref).max() / peak
        print(f"{tag} {axis}: {label} deviation {deviation:.2e} of its peak {peak:.6g}")
        assert deviation <= RELATIVE, f"{label}: {deviation:.2e} of the peak"
    # The running peak, taken at the solver's accepted steps and the events, is the exact
    # peak up to where those points fall between the samples.
    exact_peak = np.abs(ref_a[:, pulses.AXES.index(axis)]).max()
    got_peak = result[f"peak.load.a.{axis}"][-1]
    print(f"{tag} {axis}: peak.load.a.{axis} {got_peak:.9g} vs exact {exact_peak:.9g}")
    assert abs(got_peak - exact_peak) <= 1e-4 * exact_peak


def _run_linearize(out: Path, sets: list[str]) -> dict:
    """`cargo xtask linearize` on the binary of the packaged FMI 2 FMU (so that the xtask does
    not build the library again)."""
    with zipfile.ZipFile(fmu_dir() / FMUS["fmi2"][0]) as zf:
        library = zf.extract(f"binaries/{FMUS['fmi2'][1]}/StewartBumper.so", out)
    command = ["cargo", "xtask", "linearize", "--out", str(out), "--library", library]
    for s in sets:
        command += ["--set", s]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads((out / "linearization.json").read_text())


def _fmu_modes(sets: dict) -> tuple[list[float], list[float]]:
    """mode[i].frequency and mode[i].damping as fmpy reads them from the CS FMU."""
    path = str(fmu_dir() / FMUS["fmi2"][0])
    names = [f"mode[{i}].frequency" for i in range(1, 7)] + [f"mode[{i}].damping" for i in range(1, 7)]
    result = fmpy.simulate_fmu(path, stop_time=1e-4, output_interval=1e-4, start_values=sets,
                               output=names)
    return [float(result[n][0]) for n in names[:6]], [float(result[n][0]) for n in names[6:]]


@pytest.mark.parametrize("sets", [{}, {"strut.k": 52000.0, "strut.c": 260.0, "load.m": 35.0}])
def test_linearize_gives_the_model_matrices_and_modes(sets):
    with tempfile.TemporaryDirectory() as tmp:
        doc = _run_linearize(Path(tmp), [f"{k}={v}" for k, v in sets.items()])
        for name in ["A", "B", "C", "D"]:
            assert (Path(tmp) / f"{name}.csv").is_file()
    a = np.array(doc["A"])
    b = np.array(doc["B"])
    stiffness, damping, mass = runs.model_matrices(
        k=sets.get("strut.k", 44000.0), c=sets.get("strut.c", 200.0), m=sets.get("load.m", 30.78))
    mi = np.linalg.inv(mass)
    # The load's twelve states; the base's angular velocity (states 12..14) enters nothing of
    # the linear model and integrates base.alpha; the struts' Bouc–Wen states (15..20) enter
    # nothing and stay constant with the linear law.
    expected = np.zeros((21, 21))
    expected[:6, 6:12] = np.eye(6)
    expected[6:12, :6] = -mi @ stiffness
    expected[6:12, 6:12] = -mi @ damping
    assert doc["states"][12:15] == ["base.omega.x", "base.omega.y", "base.omega.z"]
    assert doc["states"][15:] == [f"strut[{i}].z" for i in range(1, 7)]
    assert np.array_equal(b[12:15], np.hstack([np.zeros((3, 3)), np.eye(3)]))
    assert not b[15:].any()
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), np.finfo(float).tiny)
    assert np.all(np.abs(a - expected) <= 1e-9 * scale), np.abs(a - expected).max()
    assert doc["inputs"][:3] == ["base.a.x", "base.a.y", "base.a.z"]
    assert np.array_equal(b[6:9, :3], -np.eye(3)) and not b[:6].any()
    assert not np.array(doc["D"]).any(), "no output feeds through the base input"
    frequencies, dampings = _fmu_modes(sets)
    for i, mode in enumerate(doc["modes"]):
        assert abs(mode["frequency"] - frequencies[i]) <= 1e-9 * frequencies[i], mode
        assert abs(mode["damping"] - dampings[i]) <= 1e-9 * dampings[i], mode
    # The modes also follow from numpy's eigenvalues of the reference A.
    w = np.linalg.eigvals(expected[:12, :12])
    w = w[w.imag > 0]
    reference = np.sort(np.abs(w) / (2 * np.pi))
    assert np.allclose(sorted(m["frequency"] for m in doc["modes"]), reference, rtol=1e-9, atol=0)


def _declared(header: Path, export: str) -> set[str]:
    return set(re.findall(rf"{export}\s+\w+TYPE\s+(\w+)\s*;", header.read_text()))


@pytest.mark.parametrize("tag", ["fmi2", "fmi3"])
def test_every_function_of_the_header_is_exported(tag):
    headers = Path(fmpy.__file__).parent / "c-code"
    declared = _declared(headers / f"{tag}Functions.h", "FMI2_Export" if tag == "fmi2" else "FMI3_Export")
    assert len(declared) == (44 if tag == "fmi2" else 75), sorted(declared)
    with tempfile.TemporaryDirectory() as tmp, zipfile.ZipFile(fmu_dir() / FMUS[tag][0]) as zf:
        binary = zf.extract(f"binaries/{FMUS[tag][1]}/StewartBumper.so", tmp)
        symbols = subprocess.run(["nm", "-D", "--defined-only", binary], check=True,
                                 capture_output=True, text=True).stdout
    exported = {line.split()[-1] for line in symbols.splitlines() if line.strip()}
    missing = sorted(declared - exported)
    assert not missing, f"not exported: {missing}"


# --- End stops and nonlinear kinematics in model exchange -----------------------------------

#: the impact of test_large_motion: Table 3's z shape scaled to a 300 g peak, on stops of
#: 15 mm, which it reaches; sampled on a 1e-4 s grid and held between samples
STOPS_PEAK_G = 300.0
STOPS_DT = 1e-4
STOPS_DURATION = 0.06
STOPS_SETTINGS = {"massModel": 2, "stop.enable": True, "stop.compression": 0.015,
                  "stop.extension": 0.015, "solver.method": 1, "solver.step": 2e-6}
#: what is compared: the running peaks and the histories
STOPS_OUTPUTS = ["load.a.z", "load.pose.z", "strut[1].force", "peak.load.a.z", "peak.stroke",
                 "peak.stopForce", "stop.contacts"]


def _stops_samples() -> tuple[np.ndarray, np.ndarray]:
    impact = pulses.TABLE3["z"]
    n = int(round(STOPS_DURATION / STOPS_DT))
    t = np.arange(n + 1) * STOPS_DT
    scale = STOPS_PEAK_G / (pulses.KAPPA_PAPER * max(abs(impact.p1), abs(impact.p2)))
    return t, pulses.double_half_sine(t, impact) * scale


def _signal(rows: list[tuple[float, float]]) -> np.ndarray:
    return np.array(rows, dtype=[("time", np.float64), ("base.a.z", np.float64)])


@functools.lru_cache(maxsize=None)
def stops_runs(tag: str, kinematics: int):
    """The same held impact through co-simulation (RK4 at 2e-6 s, steps ended at each contact
    onset and release) and through model exchange (CVode, rtol 1e-10, the record a staircase of
    input events, the contacts found by CVode's root finding on the FMU's event indicators)."""
    t, a = _stops_samples()
    start = dict(STOPS_SETTINGS, kinematics=kinematics)
    path = str(fmu_dir() / FMUS[tag][0])
    cs = fmpy.simulate_fmu(path, fmi_type="CoSimulation", stop_time=STOPS_DURATION,
                           output_interval=STOPS_DT, step_size=STOPS_DT,
                           input=_signal(list(zip(t, a))), start_values=start,
                           output=STOPS_OUTPUTS)
    rows = [(t[0], a[0])]
    for k in range(1, len(t)):
        rows += [(t[k], a[k - 1]), (t[k], a[k])]
    me_start = {k: v for k, v in start.items() if not k.startswith("solver.")}
    me = fmpy.simulate_fmu(path, fmi_type="ModelExchange", solver="CVode",
                           relative_tolerance=1e-10, stop_time=STOPS_DURATION,
                           output_interval=1e-5, input=_signal(rows), start_values=me_start,
                           output=STOPS_OUTPUTS)
    return cs, me


@pytest.mark.parametrize("tag", ["fmi2", "fmi3"])
@pytest.mark.parametrize("kinematics", [1, 2])
def test_model_exchange_finds_the_stop_contacts_of_co_simulation(tag, kinematics):
    cs, me = stops_runs(tag, kinematics)
    contacts = int(cs["stop.contacts"][-1])
    assert contacts > 0, "the impact must reach the stops"
    assert int(me["stop.contacts"][-1]) == contacts
    for name in ["peak.load.a.z", "peak.stroke", "peak.stopForce"]:
        got, ref = float(me[name][-1]), float(cs[name][-1])
        print(f"{tag} kinematics={kinematics}: {name} ME {got:.9g} CS {ref:.9g} "
              f"({abs(got - ref) / ref:.1e}); {contacts} contacts")
        assert abs(got - ref) <= 1e-4 * ref, name
    # The histories at the communication points (every tenth ME output).
    k = np.searchsorted(me["time"], cs["time"] - 1e-12)
    assert np.allclose(me["time"][k], cs["time"], rtol=0, atol=1e-9)
    for name in ["load.a.z", "load.pose.z", "strut[1].force"]:
        peak = np.abs(cs[name]).max()
        deviation = np.abs(me[name][k] - cs[name]).max() / peak
        print(f"{tag} kinematics={kinematics}: {name} deviation {deviation:.1e} of its peak")
        assert deviation <= 1e-4, name


@pytest.mark.parametrize("tag", ["fmi2", "fmi3"])
def test_contacts_are_found_without_any_input_event(tag):
    """A base acceleration held from the start (a start value, no input table: fmpy makes no
    input event at all), strong enough to throw the load onto its stops again and again: every
    contact model exchange counts comes from CVode's root finding on the FMU's event indicators,
    and the count and the peaks equal co-simulation's."""
    start = dict(STOPS_SETTINGS, kinematics=2, **{"base.a.z": 150.0 * 9.80665})
    path = str(fmu_dir() / FMUS[tag][0])
    outputs = ["stop.contacts", "peak.load.a.z", "peak.stroke", "load.pose.z"]
    cs = fmpy.simulate_fmu(path, fmi_type="CoSimulation", stop_time=0.05, output_interval=1e-4,
                           step_size=1e-4, start_values=start, output=outputs)
    me_start = {k: v for k, v in start.items() if not k.startswith("solver.")}
    me = fmpy.simulate_fmu(path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                           stop_time=0.05, output_interval=1e-5, start_values=me_start,
                           output=outputs)
    contacts = int(cs["stop.contacts"][-1])
    assert contacts >= 12, contacts
    assert int(me["stop.contacts"][-1]) == contacts
    for name in ["peak.load.a.z", "peak.stroke"]:
        got, ref = float(me[name][-1]), float(cs[name][-1])
        print(f"{tag}: {name} ME {got:.9g} CS {ref:.9g} ({abs(got - ref) / ref:.1e}); {contacts} contacts")
        assert abs(got - ref) <= 1e-4 * ref, name
