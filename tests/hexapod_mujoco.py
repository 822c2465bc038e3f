"""The bumper as an independent MuJoCo model (docs/large-motion.md): a free rigid body (mass m, inertia I_C
about C) hung on six spatial tendons between sites B_i on the fixed world (the base) and A_i on
the body, tendon stiffness k and damping c, rest length the nominal strut length l_s.

The base's translation a_O(t) is applied as the uniform body force -m a_O at C (exact for a
translating base: the world of MuJoCo is then the base frame). The hinge layout is docs/model.md §2,
written out here from the paper's Table 1 values, not read from the Rust core.

Used by tests/test_large_motion.py and bench/mujoco_step.py.
"""

import math

import mujoco
import numpy as np

G = 9.80665

#: Paper Tables 1-2 as docs/model.md §1 decodes them.
PAPER = {
    "h": 0.17402,
    "ra": 0.250,
    "rb": 0.250,
    "alpha_m": math.radians(14.58),
    "beta_s": math.radians(14.58),
    "k": 44_000.0,
    "c": 200.0,
    "m": 30.78,
    "I": ((0.2612, 0.0002, 0.0011), (0.0002, 0.3210, 0.0028), (0.0011, 0.0028, 0.2554)),
    "p": (0.308e-3, 0.794e-3, 299.404e-3),
}


def hinges(par: dict = PAPER) -> tuple[np.ndarray, np.ndarray]:
    """(B, A): base and top hinge centres, shape (6, 3), docs/model.md §2: strut 2k+1 joins the base hinge
    at 120°k + β_s to the top hinge at 120°k + 60° − α_m, strut 2k+2 joins 120°(k+1) − β_s to
    120°k + 60° + α_m."""
    third, sixth = 2 * math.pi / 3, math.pi / 3
    base, top = [], []
    for k in range(3):
        base += [third * k + par["beta_s"], third * (k + 1) - par["beta_s"]]
        top += [third * k + sixth - par["alpha_m"], third * k + sixth + par["alpha_m"]]
    b = np.array([[par["rb"] * math.cos(t), par["rb"] * math.sin(t), 0.0] for t in base])
    a = np.array([[par["ra"] * math.cos(t), par["ra"] * math.sin(t), par["h"]] for t in top])
    return b, a


def nominal_lengths(par: dict = PAPER) -> np.ndarray:
    b, a = hinges(par)
    return np.linalg.norm(a - b, axis=1)


def _xyz(v) -> str:
    return " ".join(repr(float(c)) for c in v)


def mjcf(par: dict = PAPER, timestep: float = 1e-5) -> str:
    """The MJCF text of the hexapod (RK4 integrator, no gravity)."""
    b, a = hinges(par)
    p = np.array(par["p"])
    lengths = nominal_lengths(par)
    inertia = par["I"]
    full = " ".join(repr(v) for v in (inertia[0][0], inertia[1][1], inertia[2][2],
                                      inertia[0][1], inertia[0][2], inertia[1][2]))
    sites_b = "\n".join(f'    <site name="B{i}" pos="{_xyz(row)}"/>' for i, row in enumerate(b))
    sites_a = "\n".join(f'      <site name="A{i}" pos="{_xyz(row)}"/>' for i, row in enumerate(a - p))
    tendons = "\n".join(
        f'    <spatial name="strut{i}" stiffness="{par["k"]!r}" damping="{par["c"]!r}" '
        f'springlength="{float(lengths[i])!r}"><site site="B{i}"/><site site="A{i}"/></spatial>'
        for i in range(6))
    return f"""<mujoco model="bumper">
  <option timestep="{timestep!r}" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
{sites_b}
    <body name="load" pos="{_xyz(p)}">
      <freejoint/>
      <inertial pos="0 0 0" mass="{par['m']!r}" fullinertia="{full}"/>
{sites_a}
    </body>
  </worldbody>
  <tendon>
{tendons}
  </tendon>
</mujoco>
"""


def build(par: dict = PAPER, timestep: float = 1e-5):
    model = mujoco.MjModel.from_xml_string(mjcf(par, timestep))
    return model, mujoco.MjData(model)


def run(base_a: np.ndarray, timestep: float, par: dict = PAPER) -> dict:
    """Steps the hexapod from rest with the base acceleration held over each step
    (`base_a[k]` on step k, m/s2, shape (n, 3)). Returns the peaks over the steps' ends: |load
    acceleration| per axis (absolute: strut forces / m) and the largest |l - l_s|."""
    model, data = build(par, timestep)
    body = model.body("load").id
    m = par["m"]
    lengths = nominal_lengths(par)
    peak_a = np.zeros(3)
    peak_stroke = 0.0
    for a in base_a:
        data.xfrc_applied[body, :3] = -m * a
        mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        peak_a = np.maximum(peak_a, np.abs(data.qfrc_passive[:3] / m))
        peak_stroke = max(peak_stroke, float(np.max(np.abs(data.ten_length - lengths))))
    return {"peak_load_a": peak_a, "peak_stroke": peak_stroke}
