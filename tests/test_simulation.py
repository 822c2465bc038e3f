"""Both FMUs simulated by fmpy on the paper's impacts give the core's answer.

Every run feeds a Table 3 impact (tests/pulses.py) sampled every 1e-5 s as fmpy's `input=` with
output_interval = 1e-5 s: fmpy sets each sample before the doStep that starts at its time and
sets no input derivatives, so the FMU sees the record held between samples. The same samples go
to the core as `cargo xtask simulate --hold` (the reference) and to an independent numpy
reference, the exact zero-order-hold solution of the linear model (tests/runs.py: exact_held).

The FMU integrates the relative equation throughout (it cannot know when an impact ends): its
answer is the core's stage III `continuous` reading (docs/model.md §6), which xtask simulate also runs.

Tolerance of every time-history comparison: max over the run of |load.a - reference| on each
axis within 1e-6 of the reference's peak |load.a| (over the three axes).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import pulses
import runs
from conftest import FMUS, fmu_dir

TAGS = sorted(FMUS)
RELATIVE = 1e-6

#: start-value sets of the parameter test: (id, start values, the same for --set, for exact_held)
VARIANTS = [
    ("k60000-c300-rigidBody-exact",
     {"strut.k": 60000.0, "strut.c": 300.0, "massModel": 2, "solver.method": 3},
     {"k": 60000.0, "c": 300.0, "mass_model": 2}),
    ("k60000-c300-rigidBody-dopri45",
     {"strut.k": 60000.0, "strut.c": 300.0, "massModel": 2, "solver.method": 2},
     {"k": 60000.0, "c": 300.0, "mass_model": 2}),
    ("m40-exact", {"load.m": 40.0, "solver.method": 3}, {"m": 40.0}),
]
#: the impact of the parameter test: x couples translation and rotation, so massModel matters
VARIANT_AXIS = "x"


def _check_against_core(label, run, core_sets, axis, kappa=pulses.KAPPA_PAPER):
    """Asserts the run's load.a history matches `xtask simulate --hold` within RELATIVE of the
    peak, and the peaks it reports match the core's."""
    ref = runs.core(axis, kappa, core_sets)
    diff, peak, n = runs.history_difference(run.time, run.load_a, ref.time, ref.load_a)
    message = (f"{label}: max |load.a - core| = {diff:.3e} m/s2 = {diff / peak:.2e} of the peak "
               f"{peak:.6g} m/s2 over {n} rows")
    print(message)
    assert diff <= RELATIVE * peak, message
    for i, a in enumerate(pulses.AXES):
        fmu_peak = run.final[f"peak.load.a.{a}"]
        assert abs(fmu_peak - ref.summary["peak_load_a"][i]) <= RELATIVE * peak, (label, a)


def _check_against_exact(label, run, axis, kappa=pulses.KAPPA_PAPER, **params):
    ref = runs.exact_held(axis, kappa, **params)
    diff, peak, n = runs.history_difference(run.time, run.load_a, pulses.sample_times(), ref)
    message = (f"{label}: max |load.a - exact held solution| = {diff:.3e} m/s2 = "
               f"{diff / peak:.2e} of the peak {peak:.6g} m/s2 over {n} rows")
    print(message)
    assert diff <= RELATIVE * peak, message


# --- 1. the paper's pulses, default parameters -------------------------------------------------


@pytest.mark.parametrize("axis", pulses.AXES)
@pytest.mark.parametrize("tag", TAGS)
def test_fmpy_matches_exact_held_solution(tag, axis):
    """The FMU's load.a history equals the exact solution of the linear model for the held
    record (independent of the core; measured ~1e-12 of the peak)."""
    _check_against_exact(f"{tag} {axis}", runs.fmpy_run(tag, axis), axis)


@pytest.mark.parametrize("axis", pulses.AXES)
@pytest.mark.parametrize("tag", TAGS)
def test_fmpy_matches_core_held_input(tag, axis):
    """The FMU's load.a history equals `xtask simulate --hold` on the same samples."""
    _check_against_core(f"{tag} {axis}", runs.fmpy_run(tag, axis), (), axis)


@pytest.mark.parametrize("method", [1, 2, 3])
def test_core_reads_held_record_as_held(method):
    """A held record is held: 0 on [0, 1e-5 s) and 1000 m/s2 afterwards; after the first step
    the load has seen no input, so load.a.z(1e-5 s) is exactly 0 (a regression test: the end
    of a step once read the next sample)."""
    response = runs.core_hold_step_response(method)
    assert response == 0.0, response


@pytest.mark.parametrize("tag", TAGS)
def test_outputs_are_consistent(tag):
    """peak.*, sar.* and peak.base.a.* at the end of the z run agree with the history and the
    input; the z impact drives the strokes past validity.strokeLimit (docs/model.md §7 item 7)."""
    run = runs.fmpy_run(tag, "z")
    rows = pulses.record("z")
    for i, a in enumerate(pulses.AXES):
        peak = float(np.max(np.abs(run.load_a[:, i])))
        assert run.final[f"peak.load.a.{a}"] == pytest.approx(peak, rel=1e-12, abs=1e-300)
        base = float(np.max(np.abs(rows[f"base.a.{a}"])))
        assert run.final[f"peak.base.a.{a}"] == pytest.approx(base, rel=1e-12, abs=1e-300)
        expected_sar = peak / base if base > 0 else 0.0
        assert run.final[f"sar.{a}"] == pytest.approx(expected_sar, rel=1e-12, abs=1e-300)
    assert run.final["validity.exceeded"]
    assert run.final["peak.stroke"] > 0.1 * 0.219


@pytest.mark.parametrize("tag", TAGS)
def test_lean_cosimulation_matches_exact_held_solution(tag):
    """With peak.enable = false (outputs made when read, no running peaks: docs/fmpy.md) the
    load.a history still equals the exact solution of the held record, peak.stroke and
    validity.exceeded are still tracked, and the peaks and SAR it does not track read NaN."""
    run = runs.fmpy_run(tag, "z", start_values=(("peak.enable", False),))
    _check_against_exact(f"{tag} z, peak.enable = false", run, "z")
    for a in pulses.AXES:
        for name in (f"peak.load.a.{a}", f"peak.base.a.{a}", f"sar.{a}"):
            assert math.isnan(run.final[name]), (name, run.final[name])
    observed = runs.fmpy_run(tag, "z")
    assert run.final["peak.stroke"] == observed.final["peak.stroke"]
    assert run.final["validity.exceeded"] and observed.final["validity.exceeded"]


# --- 2. Table 4 through the FMUs ---------------------------------------------------------------


@pytest.mark.parametrize("tag", TAGS)
def test_table4_theory_z_kappa_one(tag):
    """Table 4, theory, z: with kappa = 1 the peak |load.a.z| is within 1 % of 191.7 g
    (docs/model.md §7 item 1). Paper mass model (the default), stage III continuous (see module doc)."""
    run = runs.fmpy_run(tag, "z", 1.0)
    peak_g = run.final["peak.load.a.z"] / pulses.G_N
    deviation = peak_g / pulses.TABLE4_THEORY_PEAK_G["z"] - 1.0
    print(f"{tag}: kappa = 1, peak |load.a.z| = {peak_g:.2f} g ({deviation:+.2%} from 191.7 g)")
    assert abs(deviation) <= 0.01


@pytest.mark.parametrize("axis", pulses.AXES)
@pytest.mark.parametrize("tag", TAGS)
def test_table4_experiment_sar(tag, axis):
    """Table 4, experiment: with the defaults (kappa = pi/4, paper mass model) SAR = peak
    |load.a| on the impact axis / (p1 g_n) is within 1.28 percentage points of 2.21 % (x, y) and
    8.23 % (z) (docs/model.md §7 item 2). Stage III continuous (see module doc)."""
    run = runs.fmpy_run(tag, axis)
    sar = runs.table4_sar(run.final[f"peak.load.a.{axis}"], axis)
    gap = sar - pulses.TABLE4_EXPERIMENT_SAR[axis]
    print(f"{tag} {axis}: SAR {sar:.3%} vs experiment {pulses.TABLE4_EXPERIMENT_SAR[axis]:.2%} "
          f"({gap * 100:+.2f} percentage points)")
    assert abs(gap) <= pulses.TABLE4_SAR_BOUND


# --- 3. start values -------------------------------------------------------------------------


@pytest.mark.parametrize("variant", VARIANTS, ids=[v[0] for v in VARIANTS])
@pytest.mark.parametrize("tag", TAGS)
def test_start_values_move_the_result(tag, variant):
    """Parameters set as start values change the result (peaks differ from the default run by
    more than 1 %), and the changed result is the exact held solution of the changed model."""
    name, start_values, params = variant
    key = runs._key(start_values)
    run = runs.fmpy_run(tag, VARIANT_AXIS, pulses.KAPPA_PAPER, key)
    default = runs.fmpy_run(tag, VARIANT_AXIS)
    axis_i = pulses.AXES.index(VARIANT_AXIS)
    changed = run.final[f"peak.load.a.{VARIANT_AXIS}"] / default.final[f"peak.load.a.{VARIANT_AXIS}"] - 1
    print(f"{tag} {name}: peak |load.a.{VARIANT_AXIS}| moved by {changed:+.2%}")
    assert abs(changed) > 0.01
    assert np.max(np.abs(run.load_a[:, axis_i] - default.load_a[:, axis_i])) > 0.01 * np.max(
        np.abs(default.load_a[:, axis_i]))
    _check_against_exact(f"{tag} {name}", run, VARIANT_AXIS, **params)


@pytest.mark.parametrize("variant", VARIANTS, ids=[v[0] for v in VARIANTS])
@pytest.mark.parametrize("tag", TAGS)
def test_start_values_match_core(tag, variant):
    """The same parameters given to the core (`xtask simulate --set`) give the FMU's history."""
    name, start_values, _ = variant
    key = runs._key(start_values)
    run = runs.fmpy_run(tag, VARIANT_AXIS, pulses.KAPPA_PAPER, key)
    _check_against_core(f"{tag} {name}", run, key, VARIANT_AXIS)


# --- 5. the SAR comparison table -------------------------------------------------------------


def test_sar_comparison_table():
    """Writes target/fmu/sar_comparison.md and target/fmu/results.json: for each Table 3 impact
    the SAR (Table 4's: peak |load.a| on the impact axis / (p1 g_n), kappa = pi/4, paper mass
    model, stage III continuous) from the core, fmpy with FMI 2 and FMI 3, and libcosim."""
    sources = {}
    for axis in pulses.AXES:
        entry = {}
        try:
            entry["core"] = runs.core(axis).summary["peak_load_a"][pulses.AXES.index(axis)]
        except runs.CoreError as error:
            entry["core"] = None
            print(error)
        for tag in TAGS:
            entry[f"fmpy {tag}"] = runs.fmpy_run(tag, axis).final[f"peak.load.a.{axis}"]
        try:
            entry["libcosim fmi2"] = runs.libcosim_run(axis).final[f"peak.load.a.{axis}"]
        except ImportError as error:  # libcosimpy missing: the table says so
            entry["libcosim fmi2"] = None
            print(error)
        entry["exact held (numpy)"] = float(np.max(np.abs(runs.exact_held(axis)[:, pulses.AXES.index(axis)])))
        sources[axis] = entry

    names = ["core", "fmpy fmi2", "fmpy fmi3", "libcosim fmi2", "exact held (numpy)"]
    header = ("| impact | p1 | " + " | ".join(f"SAR {n}" for n in names)
              + " | Table 4 theory | Table 4 experiment | largest relative spread of the peaks |")
    lines = [
        "# SAR of the three Table 3 impacts: core, fmpy (FMI 2, FMI 3), libcosim (FMI 2)",
        "",
        "Written by `tests/test_simulation.py::test_sar_comparison_table`. Input: the Table 3 double",
        "half-sine (kappa = pi/4), sampled every 1e-5 s and held between samples; communication",
        "step 1e-5 s; 0.3 s; default parameters (paper mass model, rk4, solver.step 1e-5 s). The",
        "FMU integrates the relative equation throughout, i.e. the core's stage III `continuous`.",
        "SAR = peak |load.a| on the impact axis / (p1 g_n), Table 4's denominator.",
        "",
        header,
        "|" + "---|" * (len(names) + 5),
    ]
    results = {}
    for axis in pulses.AXES:
        entry = sources[axis]
        peaks = [v for v in entry.values() if v is not None]
        spread = (max(peaks) - min(peaks)) / max(peaks)
        cells = [f"{runs.table4_sar(entry[n], axis):.4%}" if entry[n] is not None else "n/a" for n in names]
        lines.append(f"| {axis} | {pulses.TABLE3[axis].p1:g} g | " + " | ".join(cells)
                     + f" | {pulses.TABLE4_THEORY_SAR[axis]:.2%} | {pulses.TABLE4_EXPERIMENT_SAR[axis]:.2%}"
                     + f" | {spread:.1e} |")
        results[axis] = {
            n: None if entry[n] is None else {"peak_load_a": entry[n], "sar": runs.table4_sar(entry[n], axis)}
            for n in names
        }
    text = "\n".join(lines) + "\n"
    (fmu_dir() / "sar_comparison.md").write_text(text)
    (fmu_dir() / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print("\n" + text)
    for axis in pulses.AXES:
        peaks = [v["peak_load_a"] for v in results[axis].values() if v is not None]
        assert len(peaks) == len(names), f"{axis}: a source is missing"
        assert max(peaks) - min(peaks) <= RELATIVE * max(peaks), (axis, results[axis])
        assert all(math.isfinite(p) for p in peaks)


def test_core_records_every_sample():
    """`xtask simulate --out` has a row at every 1e-5 s from 0 to 0.3 s."""
    missing = runs.missing_rows(runs.core("z").time)
    assert missing == [], f"rows missing at t = {missing[:5]} s"
