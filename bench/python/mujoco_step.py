"""Time of one MuJoCo mj_step on the bumper's hexapod (tests/hexapod_mujoco.py: six spatial
tendons, free body, RK4 integrator) at the Rust benchmark's step and constant input, for
`cargo bench -p stewart-bumper-bench --bench large_motion` (which runs this script and prints
the ratio). Two figures: mj_step called from a Python loop (includes the binding's call
overhead) and the same steps inside `mujoco.rollout` (the C loop, no Python per step); the
benchmark compares with the rollout figure, MuJoCo's own cost.

Prints one JSON line: {"mj_step_python_ns": ..., "mj_step_rollout_ns": ..., "mujoco": version}.
"""

import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from mujoco import rollout  # noqa: E402

import hexapod_mujoco as hexapod  # noqa: E402

H = 1e-5
#: the Rust benchmark's constant ü (about the z impact's peak), as a_O with ε = 0
A_O = np.array([50.0, -30.0, -1.55e4])
STEPS = 20_000
ROUNDS = 7


def python_loop(model, data) -> float:
    body = model.body("load").id
    data.xfrc_applied[body, :3] = -hexapod.PAPER["m"] * A_O
    start = time.perf_counter()
    for _ in range(STEPS):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - start) / STEPS * 1e9


def rollout_loop(model, data) -> float:
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    mujoco.mj_resetData(model, data)
    state = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    xfrc = np.zeros((1, 1, 6 * model.nbody))
    xfrc[0, 0, 6 * model.body("load").id: 6 * model.body("load").id + 3] = -hexapod.PAPER["m"] * A_O
    start = time.perf_counter()
    rollout.rollout(model, data, state[None, :], xfrc, control_spec=mujoco.mjtState.mjSTATE_XFRC_APPLIED,
                    nstep=STEPS)
    return (time.perf_counter() - start) / STEPS * 1e9


def main() -> None:
    model, data = hexapod.build(timestep=H)
    python_ns = statistics.median(python_loop(model, data) for _ in range(ROUNDS))
    rollout_ns = statistics.median(rollout_loop(model, data) for _ in range(ROUNDS))
    print(json.dumps({"mj_step_python_ns": python_ns, "mj_step_rollout_ns": rollout_ns,
                      "mujoco": mujoco.__version__}))


if __name__ == "__main__":
    main()
