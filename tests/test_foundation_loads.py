"""The foundation loads `base.F.*`, `base.M.*` (docs/model.md §12) from fmpy's co-simulation,
against the load's momentum balance computed here with numpy from the pose outputs alone: no
acceleration, rate or strut force of the FMU enters the reference.

Nonlinear kinematics under gravity; the base translates at a constant a_O (base axes) while it
turns about a fixed axis at a constant ε, so that its orientation in an inertial frame is
R_b(t) = exp(½ ε t²) and its origin accelerates at R_b a_O. From `load.pose.*` (d and the rotation
vector of R): C's inertial position relative to the base origin, R_b (p + d), differenced twice
plus R_b a_O, is C's absolute acceleration; the load's inertial attitude R_b R, differenced, gives
ω, and H_C = R_b R I_C (R_b R)ᵀ ω, differenced, dH_C/dt. Then (base axes)
F = −m (a_C + g e_z), M_O = −(p + d) × m (a_C + g e_z) − R_bᵀ dH_C/dt. The differences are
central at the 10 µs output interval; their truncation bounds the agreement.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import fmpy

H = 1e-5
DURATION = 0.03
G = 9.80665
A_O = np.array([30.0, -20.0, 60.0])
EPS = np.array([8.0, -5.0, 20.0])
#: The Table 2 load (parameters' defaults, read back from the FMU below).
AXES = "xyz"


def run(path):
    n = int(round(DURATION / H))
    columns = [f"base.a.{a}" for a in AXES] + [f"base.alpha.{a}" for a in AXES]
    signal = np.zeros(2, dtype=[("time", np.float64)] + [(c, np.float64) for c in columns])
    signal["time"] = [0.0, DURATION]
    for c, v in zip(columns, np.concatenate([A_O, EPS])):
        signal[c] = v
    pose = [f"load.pose.{a}" for a in AXES] + [f"load.pose.r{a}" for a in AXES]
    loads = [f"base.F.{a}" for a in AXES] + [f"base.M.{a}" for a in AXES]
    params = ["load.m", "load.p.x", "load.p.y", "load.p.z"] + [
        f"load.I.{e}" for e in ("xx", "yy", "zz", "xy", "xz", "yz")]
    result = fmpy.simulate_fmu(
        str(path), fmi_type="CoSimulation", start_time=0.0, stop_time=n * H, output_interval=H,
        step_size=H, input=signal,
        start_values={"kinematics": 2, "massModel": 2, "gravity": G, "solver.step": H},
        output=pose + loads + params)
    return result, pose, loads


@pytest.mark.parametrize("tag", ["fmi2", "fmi3"])
def test_foundation_loads_follow_the_momentum_balance_of_the_pose(tag, fmu2_path, fmu3_path):
    path = fmu2_path if tag == "fmi2" else fmu3_path
    result, pose, loads = run(path)
    t = np.asarray(result["time"])
    last = lambda name: float(result[name][-1])
    m = last("load.m")
    p = np.array([last(f"load.p.{a}") for a in AXES])
    xx, yy, zz, xy, xz, yz = (last(f"load.I.{e}") for e in ("xx", "yy", "zz", "xy", "xz", "yz"))
    inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    d = np.stack([result[n] for n in pose[:3]], axis=1)
    theta = np.stack([result[n] for n in pose[3:]], axis=1)
    got = np.stack([result[n] for n in loads], axis=1)
    base = Rotation.from_rotvec(0.5 * np.outer(t * t, EPS)).as_matrix()
    attitude = base @ Rotation.from_rotvec(theta).as_matrix()
    centre = np.einsum("kij,kj->ki", base, p + d)
    # Interior points, from the third (the input steps at t = 0).
    k = np.arange(3, len(t) - 2)
    accel_inertial = (centre[k + 1] - 2 * centre[k] + centre[k - 1]) / H**2 \
        + np.einsum("kij,j->ki", base[k], A_O)

    def omega_at(j):
        rate = (attitude[j + 1] - attitude[j - 1]) / (2 * H)
        w = rate @ np.swapaxes(attitude[j], 1, 2)  # [ω]× in inertial axes
        return np.stack([w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]], axis=1)

    def momentum_at(j):
        world = attitude[j] @ inertia @ np.swapaxes(attitude[j], 1, 2)
        return np.einsum("kij,kj->ki", world, omega_at(j))

    h_dot = (momentum_at(k + 1) - momentum_at(k - 1)) / (2 * H)
    to_base = np.swapaxes(base[k], 1, 2)
    a_c = np.einsum("kij,kj->ki", to_base, accel_inertial)
    weighted = -m * (a_c + np.array([0.0, 0.0, G]))
    moment = np.cross(p + d[k], weighted) - np.einsum("kij,kj->ki", to_base, h_dot)
    force_error = np.max(np.linalg.norm(got[k, :3] - weighted, axis=1)) \
        / np.max(np.linalg.norm(weighted, axis=1))
    moment_error = np.max(np.linalg.norm(got[k, 3:] - moment, axis=1)) \
        / np.max(np.linalg.norm(moment, axis=1))
    print(f"{tag}: foundation loads against the momentum balance of the pose outputs: force "
          f"{force_error:.2e}, moment {moment_error:.2e} (relative to the peaks "
          f"{np.max(np.linalg.norm(weighted, axis=1)):.0f} N, "
          f"{np.max(np.linalg.norm(moment, axis=1)):.1f} N.m)")
    assert force_error < 1e-6 and moment_error < 1e-6, (force_error, moment_error)
