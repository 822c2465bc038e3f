"""The two-way system ShockPulse -> Foundation <-> StewartBumper: an independent monolithic
solution in numpy/scipy, and its runs in libcosim (from `OspSystemStructure.xml`) and in fmpy's SSP
master (`BumperOnDeck.ssp`), both written by `cargo xtask ssp`.

The monolithic model integrates the deck and the bumper together (docs/model.md §4, §12, §13),
built here from the paper's data (`runs.model_matrices`, not the FMU's code): with q_u the load's
coordinates relative to the deck (linear model, the deck does not rotate) and r the deck's
displacement relative to the hull, per axis of the deck,

    M q̈_u + C q̇_u + K q_u = -M [a_d; 0]          (the bumper on the deck)
    F = (K q_u + C q̇_u)[:3]                       (the struts' pull on the deck, base.F)
    m_d a_d = -k_d r - c_d ṙ + F,  a_d = a_h + r̈  (the deck on the hull)

so a_d = (F - k_d r - c_d ṙ)/m_d and the load's absolute acceleration is
q̈ = -M^-1 (K q_u + C q̇_u). The hull's acceleration a_h is the Table 3 z impact (eq. 21-22),
integrated by scipy's DOP853 at rtol 1e-11 piecewise between its breakpoints (t0, t1, t2), the
peaks read on a 1 µs grid of its dense output.
"""

from __future__ import annotations

import functools
import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import pulses
import runs
from conftest import fmu_dir


@functools.lru_cache(maxsize=None)
def deck_start_values() -> tuple[float, float, float]:
    """deck.m, deck.k.z, deck.c.z as the Foundation FMU's modelDescription states them (the
    coupled runs use the start values)."""
    import fmpy

    md = fmpy.read_model_description(str(fmu_dir() / "Foundation-fmi2.fmu"))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    return start["deck.m"], start["deck.k.z"], start["deck.c.z"]

#: the run: the z impact, long enough for both peaks (the pulse ends at 13 ms)
STOP_TIME = 0.04
IMPACT = pulses.TABLE3["z"]


@dataclass(frozen=True)
class Peaks:
    load_a: float  # peak |load.a.z| [m/s2]
    base_f: float  # peak |base.F| [N]


def hull_a(t: float) -> float:
    return float(pulses.double_half_sine(np.array([t]), IMPACT)[0])


@functools.lru_cache(maxsize=None)
def monolithic(load_m: float = 30.78, rigid: bool = False, stop_time: float = STOP_TIME):
    """Times, load.a.z and |F| of the coupled linear model with the deck of the Foundation's start
    values (rigid: the bumper on the hull)."""
    from scipy.integrate import solve_ivp

    deck_m, deck_k, deck_c = deck_start_values()

    stiffness, damping, mass = runs.model_matrices(m=load_m)
    mi = np.linalg.inv(mass)

    def rhs(t, x):
        q, qd, r, rd = x[:6], x[6:12], x[12:15], x[15:18]
        wrench = stiffness @ q + damping @ qd
        force = wrench[:3]
        ah = np.array([0.0, 0.0, hull_a(t)])
        if rigid:
            ad, rdd = ah, np.zeros(3)
        else:
            ad = (force - deck_k * r - deck_c * rd) / deck_m
            rdd = ad - ah
        base = np.concatenate([ad, np.zeros(3)])
        qdd = -mi @ wrench - base
        return np.concatenate([qd, qdd, rd, rdd])

    edges = [0.0, IMPACT.t0, IMPACT.t1, IMPACT.t2, stop_time]
    x = np.zeros(18)
    times, states = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=1e-11, atol=1e-14, dense_output=True)
        assert sol.success, sol.message
        grid = np.linspace(a, b, int(round((b - a) / 1e-6)) + 1)
        times.append(grid)
        states.append(sol.sol(grid))
        x = sol.y[:, -1]
    t = np.concatenate(times)
    xs = np.concatenate(states, axis=1)
    wrench = stiffness @ xs[:6] + damping @ xs[6:12]
    load_a = -(mi @ wrench)[2]
    force = np.linalg.norm(wrench[:3], axis=0)
    return t, load_a, force


def monolithic_peaks(**kw) -> Peaks:
    _, load_a, force = monolithic(**kw)
    return Peaks(load_a=float(np.max(np.abs(load_a))), base_f=float(np.max(force)))


#: the bumper's internal step in the coupled runs [s]: 1 µs, so that its running peaks sample the
#: response as finely as the monolithic grid does (at its default 10 µs the sampling of the peak,
#: about 1e-5 of it, would hide the coupling error at the smaller steps)
BUMPER_SOLVER_STEP = 1e-6


def _system_dir(step: float) -> Path:
    """A copy of OspSystemStructure.xml with BaseStepSize = step and the bumper's solver.step =
    BUMPER_SOLVER_STEP as an InitialValue, beside links to the FMUs and their OspModelDescriptions
    (libcosim reads both from the folder of the FMU's source)."""
    work = Path(tempfile.mkdtemp(prefix="stewart-bumper-coupled-"))
    for name in ("ShockPulse", "Foundation", "StewartBumper"):
        for file in (f"{name}-fmi2.fmu", f"{name}_OspModelDescription.xml"):
            (work / file).symlink_to(fmu_dir() / file)
    text = (fmu_dir() / "OspSystemStructure.xml").read_text()
    start = text.index("<BaseStepSize>") + len("<BaseStepSize>")
    end = text.index("</BaseStepSize>")
    text = text[:start] + repr(step) + text[end:]
    bumper = '<Simulator name="bumper" source="StewartBumper-fmi2.fmu"/>'
    assert bumper in text
    text = text.replace(bumper, (
        '<Simulator name="bumper" source="StewartBumper-fmi2.fmu"><InitialValues>'
        f'<InitialValue variable="solver.step"><Real value="{BUMPER_SOLVER_STEP!r}"/></InitialValue>'
        '</InitialValues></Simulator>'))
    (work / "OspSystemStructure.xml").write_text(text)
    return work


def libcosim_peaks(step: float, stop_time: float = STOP_TIME) -> Peaks:
    """The system in libcosim from its OspSystemStructure.xml at communication step `step`: the
    bumper's running peaks peak.load.a.z and peak.base.F at the stop time."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    work = _system_dir(step)
    try:
        execution = CosimExecution.from_osp_config_file(str(work / "OspSystemStructure.xml"))
        bumper = execution.slave_index_from_instance_name("bumper")
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(bumper)}
        last = CosimObserver.create_last_value()
        assert execution.add_observer(observer=last)
        n = int(round(stop_time / step))
        assert execution.simulate_until(target_time=int(round(n * step * 1e9)))
        load, force = last.last_real_values(bumper, [refs["peak.load.a.z"], refs["peak.base.F"]])
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return Peaks(load_a=load, base_f=force)


def fmpy_peaks(step: float, stop_time: float = STOP_TIME) -> Peaks:
    """The system in fmpy's SSP master (BumperOnDeck.ssp) at communication step `step`."""
    from fmpy.ssp.ssd import Parameter, ParameterSet
    from fmpy.ssp.simulation import simulate_ssp

    n = int(round(stop_time / step))
    parameters = ParameterSet(name="coupled", parameters=[
        Parameter(name="bumper.solver.step", type="Real", value=BUMPER_SOLVER_STEP)])
    result = simulate_ssp(str(fmu_dir() / "BumperOnDeck.ssp"), start_time=0.0,
                          stop_time=(n - 0.5) * step, step_size=step, parameter_set=parameters)
    return Peaks(load_a=float(result["bumper.peak.load.a.z"][-1]),
                 base_f=float(result["bumper.peak.base.F"][-1]))


def relative_errors(got: Peaks, ref: Peaks) -> tuple[float, float]:
    return abs(got.load_a - ref.load_a) / ref.load_a, abs(got.base_f - ref.base_f) / ref.base_f


def order(errors: list[float]) -> list[float]:
    """log2 of successive error ratios (steps halving)."""
    return [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
