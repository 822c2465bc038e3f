"""Large-motion dynamics (docs/large-motion.md) against an independent multibody engine: the core's
nonlinear kinematics (`cargo xtask simulate --set kinematics=2`) and MuJoCo's hexapod of six
spatial tendons (tests/hexapod_mujoco.py) on the same held input, at amplitudes where the
paper's linear model is off by more than 2 %: the z and x impacts of Table 3 scaled to a 300 g
peak, and an oblique impact.

Both integrate with RK4 at 1e-5 s and see the base acceleration held over each step at its
mid-step value (the record is held by the core, set as the body force before each mj_step), so
the comparison measures the mechanics, not the input's sampling. MuJoCo's own convergence is
checked by halving its step. The table of the comparison (nonlinear and linear against MuJoCo)
is written to <target>/large_motion/mujoco.json and printed.
"""

import json
import math

import numpy as np
import pytest

import hexapod_mujoco as hexapod
import pulses
import runs
from conftest import target_dir

H = 1e-5
DURATION = 0.15
PEAK_G = 300.0
TOLERANCE = 0.005  # nonlinear vs MuJoCo, relative, on peak load acceleration and peak stroke

#: name -> (Table 3 shape, unit direction)
CASES = {
    "z": (pulses.TABLE3["z"], (0.0, 0.0, 1.0)),
    "x": (pulses.TABLE3["x"], (1.0, 0.0, 0.0)),
    "oblique": (pulses.TABLE3["z"], tuple(np.array([1.0, 0.5, -1.0]) / 1.5)),
}

RIGID_BODY = (("massModel", 2),)
NONLINEAR = RIGID_BODY + (("kinematics", 2),)


def held_input(case: str, timestep: float) -> np.ndarray:
    """a_O on each step [m/s2], shape (n, 3): the scaled pulse at the step's midpoint."""
    impact, direction = CASES[case]
    n = int(round(DURATION / timestep))
    mid = (np.arange(n) + 0.5) * timestep
    scale = PEAK_G / (pulses.KAPPA_PAPER * max(abs(impact.p1), abs(impact.p2)))
    a = pulses.double_half_sine(mid, impact) * scale
    return np.outer(a, direction)


def record(case: str, workdir) -> object:
    a = held_input(case, H)
    t = np.arange(a.shape[0] + 1) * H
    rows = ["time,base.a.x,base.a.y,base.a.z"]
    rows += [",".join(repr(float(v)) for v in (t[k], *a[k])) for k in range(a.shape[0])]
    rows.append(f"{float(t[-1])!r},0.0,0.0,0.0")
    path = workdir / f"large-{case}.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def core_peaks(path, sets) -> dict:
    run = runs.xtask_simulate(path, sets + (("solver.step", H), ("solver.method", 1)),
                              duration=DURATION)
    return {"peak_load_a": np.array(run.summary["peak_load_a"]),
            "peak_stroke": run.summary["peak_stroke"]}


def rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("large")
    table = {}
    for case in CASES:
        path = record(case, workdir)
        mj = hexapod.run(held_input(case, H), H)
        table[case] = {
            "mujoco": mj,
            "nonlinear": core_peaks(path, NONLINEAR),
            "linear": core_peaks(path, RIGID_BODY),
        }
    rows = {}
    for case, r in table.items():
        ref_a = float(np.max(r["mujoco"]["peak_load_a"]))
        ref_s = r["mujoco"]["peak_stroke"]
        rows[case] = {
            "mujoco_peak_load_a_g": ref_a / hexapod.G,
            "mujoco_peak_stroke_mm": ref_s * 1e3,
            **{f"{k}_diff_peak_load_a": rel(float(np.max(r[k]["peak_load_a"])), ref_a)
               for k in ("nonlinear", "linear")},
            **{f"{k}_diff_peak_stroke": rel(r[k]["peak_stroke"], ref_s)
               for k in ("nonlinear", "linear")},
        }
    out = target_dir() / "large_motion"
    out.mkdir(parents=True, exist_ok=True)
    (out / "mujoco.json").write_text(json.dumps(rows, indent=2))
    print("\ncase      MuJoCo peak a [g]  stroke [mm]  nonlinear diff a / stroke   linear diff a / stroke")
    for case, r in rows.items():
        print(f"{case:8s}  {r['mujoco_peak_load_a_g']:16.3f}  {r['mujoco_peak_stroke_mm']:11.3f}"
              f"  {r['nonlinear_diff_peak_load_a']:11.2e} / {r['nonlinear_diff_peak_stroke']:9.2e}"
              f"  {r['linear_diff_peak_load_a']:11.2e} / {r['linear_diff_peak_stroke']:9.2e}")
    return table, rows


@pytest.mark.parametrize("case", list(CASES))
def test_nonlinear_matches_mujoco(comparison, case):
    _, rows = comparison
    r = rows[case]
    assert r["nonlinear_diff_peak_load_a"] < TOLERANCE, r
    assert r["nonlinear_diff_peak_stroke"] < TOLERANCE, r


@pytest.mark.parametrize("case", list(CASES))
def test_linear_differs_at_these_amplitudes(comparison, case):
    """The premise: at these amplitudes the paper's linear model is off by at least 2 % on one
    of the two peaks (its difference is reported in the table)."""
    _, rows = comparison
    r = rows[case]
    assert max(r["linear_diff_peak_load_a"], r["linear_diff_peak_stroke"]) >= 0.02, r


def test_mujoco_is_converged_at_its_step():
    """Halving MuJoCo's step moves its peaks by far less than the comparison's tolerance."""
    fine = hexapod.run(held_input("z", H / 2), H / 2)
    coarse = hexapod.run(held_input("z", H), H)
    assert rel(np.max(coarse["peak_load_a"]), np.max(fine["peak_load_a"])) < TOLERANCE / 10
    assert rel(coarse["peak_stroke"], fine["peak_stroke"]) < TOLERANCE / 10


def test_core_refuses_bad_large_motion_settings(tmp_path):
    path = record("z", tmp_path)
    for sets, name in [
        ((("kinematics", 3),), "kinematics"),
        ((("kinematics", 2),), "massModel"),
        (NONLINEAR + (("solver.method", 3),), "solver.method"),
        ((("stop.compression", -0.01),), "stop.compression"),
        ((("stop.k", -1.0),), "stop.k"),
    ]:
        with pytest.raises(runs.CoreError, match=name.replace(".", r"\.")):
            runs.xtask_simulate(path, sets, duration=1e-4)


def test_readme_quotes_the_generated_large_motion_table():
    """docs/large-motion.md's table is the one `cargo xtask paper` writes (run before pytest in
    scripts/test.sh), so that the figures it quotes are the code's."""
    table = target_dir() / "paper" / "large_motion.md"
    assert table.is_file(), f"{table} missing: run `cargo xtask paper` first"
    readme = (runs.ROOT / "docs" / "large-motion.md").read_text()
    assert table.read_text() in readme, "docs/large-motion.md's table differs from large_motion.md"


#: The FMU run below: nonlinear kinematics with stops half the default travel, so that the z
#: impact at PEAK_G reaches them.
FMU_STOPS = NONLINEAR + (("stop.enable", 1), ("stop.compression", 0.015), ("stop.extension", 0.015))


def test_fmu_nonlinear_with_stops_matches_the_core(fmu, tmp_path):
    """The built FMU (fmpy, co-simulation, step H) with kinematics = 2 and end stops on the z
    impact equals the core (`cargo xtask simulate` on the same held record) on the peaks and
    the stop contacts."""
    import fmpy

    tag, path = fmu
    csv = record("z", tmp_path)
    a = held_input("z", H)
    n = a.shape[0]
    signal = np.zeros(n + 1, dtype=[("time", np.float64), ("base.a.x", np.float64),
                                    ("base.a.y", np.float64), ("base.a.z", np.float64)])
    signal["time"] = np.arange(n + 1) * H
    for i, axis in enumerate("xyz"):
        signal[f"base.a.{axis}"][:n] = a[:, i]
    sets = FMU_STOPS + (("solver.step", H), ("solver.method", 1))
    start = {name: (bool(value) if name == "stop.enable" else value) for name, value in sets}
    outputs = ["peak.load.a.x", "peak.load.a.y", "peak.load.a.z", "peak.stroke",
               "stop.contacts", "peak.stopForce"]
    result = fmpy.simulate_fmu(str(path), fmi_type="CoSimulation", start_time=0.0,
                               stop_time=DURATION, output_interval=H, step_size=H, input=signal,
                               start_values=start, output=outputs)
    final = {name: result[name][-1].item() for name in outputs}
    core = runs.xtask_simulate(csv, sets, duration=DURATION).summary
    assert core["stop_contacts"] > 0, "the case must reach the stops"
    assert final["stop.contacts"] == core["stop_contacts"], tag
    got_a = [final[f"peak.load.a.{axis}"] for axis in "xyz"]
    assert rel(got_a[2], core["peak_load_a"][2]) < 1e-6, (tag, got_a, core["peak_load_a"])
    assert rel(max(got_a), max(core["peak_load_a"])) < 1e-6, tag
    assert rel(final["peak.stroke"], core["peak_stroke"]) < 1e-6, tag
    assert rel(final["peak.stopForce"], core["peak_stop_force"]) < 1e-6, tag
