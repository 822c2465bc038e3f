"""libcosimpy 0.0.6 (the Open Simulation Platform's libcosim) runs the FMI 2 FMU on the paper's
impacts and gets the core's answer.

The FMU is a local slave of an execution with a fixed step of 1e-5 s; before each step from t_i
an override manipulator sets base.a.x|y|z to the record's sample at t_i, so each sample is held
over its step, exactly as fmpy feeds it (tests/runs.py: libcosim_run). The reference is the core's
held-input answer (`cargo xtask simulate --hold`) and the exact held solution of the linear model.
The FMU integrates the relative equation throughout: the core's stage III `continuous` reading.

Input timing: libcosim applies an override set before execution.step() to the step that starts at
the current time (checked below: its history lines up with fmpy's row for row, and a record
shifted by one step is far off), so no shifted record is needed.

FMI 3 is not tried: libcosimpy 0.0.6 crashes in add_local_slave on FMI 3 FMUs (RESEARCH.md).
"""

from __future__ import annotations

import numpy as np
import pytest

import pulses
import runs

import libcosimpy  # noqa: F401  (pinned in tests/requirements.txt: a missing engine fails, not skips)

RELATIVE = 1e-6


def test_libcosim_z_peak_matches_core():
    """The z impact: libcosim's peak.load.a.z equals the core's peak within 1e-6 of it."""
    run = runs.libcosim_run("z")
    assert run.final["time"] == pytest.approx(pulses.STOP_TIME, abs=1e-12)
    core = runs.core("z")
    ours, theirs = run.final["peak.load.a.z"], core.summary["peak_load_a"][2]
    print(f"libcosim peak |load.a.z| {ours!r}, core {theirs!r}: difference {abs(ours - theirs) / theirs:.2e} of the peak")
    assert abs(ours - theirs) <= RELATIVE * theirs
    # ... and the peak that it reports is that of its history.
    assert ours == pytest.approx(float(np.max(np.abs(run.load_a[:, 2]))), rel=1e-12)


def test_libcosim_z_history_matches_core():
    """The z impact: libcosim's load.a history equals the core's held-input answer within 1e-6
    of the peak (see also
    test_simulation.py::test_core_reads_held_record_as_held)."""
    run = runs.libcosim_run("z")
    core = runs.core("z")
    diff, peak, n = runs.history_difference(run.time, run.load_a, core.time, core.load_a)
    message = f"libcosim z: max |load.a - core| = {diff:.3e} m/s2 = {diff / peak:.2e} of the peak over {n} rows"
    print(message)
    assert diff <= RELATIVE * peak, message


@pytest.mark.parametrize("axis", pulses.AXES)
def test_libcosim_matches_exact_held_solution(axis):
    """libcosim's load.a history equals the exact held solution of the linear model (x and y as
    well as z: each run takes about a second)."""
    run = runs.libcosim_run(axis)
    ref = runs.exact_held(axis)
    diff, peak, n = runs.history_difference(run.time, run.load_a, pulses.sample_times(), ref)
    print(f"libcosim {axis}: max |load.a - exact held| = {diff:.3e} m/s2 = {diff / peak:.2e} of the peak")
    assert diff <= RELATIVE * peak


def test_libcosim_input_timing_is_that_of_fmpy():
    """libcosim and fmpy give the same FMI 2 history row for row (no one-step shift of the
    input); shifted by one row they differ by far more than the tolerance."""
    cosim = runs.libcosim_run("z")
    fmpy_run = runs.fmpy_run("fmi2", "z")
    diff, peak, n = runs.history_difference(cosim.time, cosim.load_a, fmpy_run.time, fmpy_run.load_a)
    shifted = float(np.max(np.abs(cosim.load_a[1:n] - fmpy_run.load_a[: n - 1])))
    print(f"libcosim vs fmpy (FMI 2), z: {diff / peak:.2e} of the peak; shifted one step: {shifted / peak:.2e}")
    assert diff <= RELATIVE * peak
    assert shifted > 100 * RELATIVE * peak
