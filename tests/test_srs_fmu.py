"""The FMUs' shock-spectrum features (issue "Shock qualification", item 3), through fmpy 0.3.32.

* The bumper's running SRS (`srs.enable`): at the end of a run, `srs.base.z[k]` and
  `srs.load.z[k]` equal the core's batch SRS (`cargo xtask srs`, ζ = 0.05, 1/6 octave 2 Hz–1 kHz)
  of the FMU's own sampled input and output, written to CSV, within 0.5 %. The input is the
  Table 3 z impact held over each communication step of 1e-5 s (what fmpy does: no input
  derivatives), the batch SRS reads the same samples linear between them; the run lasts 0.8 s,
  longer than the pulse plus the batch SRS's residual period (0.5 s at 2 Hz).
* The ShockPulse FMU's synthesized kind (`source` = 3): the a.* it plays, sampled at the
  synthesis's own rate, has a maximax SRS computed by endaq-python 1.5.3 (not by the project)
  within ±1.5 dB of the D-V-A target min(D ω², V ω, A) at every 1/12-octave point of the band,
  lies along the direction given, and ends at rest (final velocity and displacement below 1e-6
  of their peaks).
"""

from __future__ import annotations

import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pulses
from conftest import ROOT, fmu_dir, xtask

DAMPING = 0.05
TOLERANCE = 0.005
H = 1e-5
STOP = 0.8


@pytest.fixture(scope="module")
def work():
    path = Path(tempfile.mkdtemp(prefix="stewart-bumper-srs-fmu-"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def srs_names(what: str, n: int) -> list[str]:
    return [f"{what}[{k}]" for k in range(1, n + 1)]


@pytest.fixture(scope="module")
def bumper_run(fmu2_path):
    """The bumper FMU (FMI 2) with srs.enable, stepped by hand in fmpy: base.a.z = the Table 3 z
    pulse at each step's start, load.a.z read after each step. Returns the samples and the
    srs.* outputs at the end."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu2_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    n = sum(1 for name in vr if name.startswith("srs.frequency["))
    unzipped = extract(str(fmu2_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bumper")
    try:
        fmu.instantiate()
        fmu.setBoolean([vr["srs.enable"]], [True])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        steps = int(round(STOP / H))
        t = np.arange(steps + 1) * H
        base = pulses.double_half_sine(t, pulses.TABLE3["z"])
        load = np.empty_like(t)
        vr_base, vr_load = [vr["base.a.z"]], [vr["load.a.z"]]
        load[0] = fmu.getReal(vr_load)[0]
        for k in range(steps):
            fmu.setReal(vr_base, [float(base[k])])
            fmu.doStep(currentCommunicationPoint=float(t[k]), communicationStepSize=H)
            load[k + 1] = fmu.getReal(vr_load)[0]
        outputs = {}
        for what in ("srs.frequency", "srs.base.z", "srs.load.z", "srs.ratio.z", "srs.base.x"):
            outputs[what] = np.array(fmu.getReal([vr[name] for name in srs_names(what, n)]))
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return t, base, load, outputs


def test_running_srs_equals_the_core_srs_of_the_fmus_own_samples(bumper_run, work):
    t, base, load, srs = bumper_run
    record = work / "bumper-run.csv"
    pd.DataFrame({"time": t, "base": base, "load": load}).to_csv(record, index=False, float_format="%.17g")
    out = work / "bumper-run-srs.csv"
    subprocess.run(xtask() + ["srs", "--input", str(record), "--out", str(out), "--damping", repr(DAMPING),
                              "--octave", "6", "--fmin", "2", "--fmax", "1000"],
                   cwd=ROOT, check=True, capture_output=True, text=True)
    core = pd.read_csv(out)
    assert list(core.columns) == ["frequency", "base", "load"]
    np.testing.assert_allclose(srs["srs.frequency"], core["frequency"], rtol=1e-12)
    for what, column in (("srs.base.z", "base"), ("srs.load.z", "load")):
        deviation = np.abs(srs[what] / core[column].to_numpy() - 1.0)
        worst = int(np.argmax(deviation))
        print(f"{what}: largest deviation from the core's SRS {100 * deviation[worst]:.4f} % "
              f"at {srs['srs.frequency'][worst]:.4g} Hz")
        assert deviation[worst] <= TOLERANCE, (what, srs["srs.frequency"][worst], srs[what][worst],
                                               core[column][worst])
    # The ratio is load over base; the x channels saw nothing (0, and 0/0 read 0).
    np.testing.assert_allclose(srs["srs.ratio.z"], srs["srs.load.z"] / srs["srs.base.z"], rtol=1e-15)
    assert not srs["srs.base.x"].any()


# --- ShockPulse source = 3 ------------------------------------------------------------------------

D, V, A = 0.02, 2.0, 2000.0
FMIN, FMAX, DURATION = 10.0, 400.0, 0.4
DIRECTION = (1.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def synthesized_pulse(fmu2_path):
    import fmpy

    dt = 1.0 / (20.0 * FMAX)  # the synthesis's sample rate
    result = fmpy.simulate_fmu(
        str(fmu_dir() / "ShockPulse-fmi2.fmu"),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=DURATION + 0.01,
        step_size=dt,
        output_interval=dt,
        start_values={"source": 3, "dva.D": D, "dva.V": V, "dva.A": A, "dva.fmin": FMIN, "dva.fmax": FMAX,
                      "dva.duration": DURATION, "dva.seed": 5, "direction.x": DIRECTION[0],
                      "direction.y": DIRECTION[1], "direction.z": DIRECTION[2]},
        output=["a.x", "a.y", "a.z"],
    )
    return np.asarray(result["time"]), np.stack([result[f"a.{a}"] for a in pulses.AXES], axis=1)


def test_synthesized_pulse_matches_its_target_by_endaq(synthesized_pulse):
    from endaq.calc.shock import shock_spectrum

    t, a = synthesized_pulse
    unit = np.asarray(DIRECTION) / np.linalg.norm(DIRECTION)
    along = a @ unit
    peak = np.abs(along).max()
    # Along the direction: what is left across it is rounding.
    assert np.abs(a - np.outer(along, unit)).max() <= 1e-12 * peak
    n = int(math.floor(12 * math.log2(FMAX / FMIN) + 1e-9))
    freqs = FMIN * 2.0 ** (np.arange(n + 1) / 12)
    w = 2 * np.pi * freqs
    target = np.minimum(np.minimum(D * w**2, V * w), A)
    frame = pd.DataFrame({"a": along}, index=pd.Index(t, name="time"))
    srs = shock_spectrum(frame, freqs=freqs, damp=DAMPING, mode="srs", max_time=None)["a"].to_numpy()
    db = 20 * np.log10(srs / target)
    worst = int(np.argmax(np.abs(db)))
    print(f"synthesized pulse: worst {db[worst]:+.3f} dB at {freqs[worst]:.4g} Hz (endaq), "
          f"peak {peak / pulses.G_N:.1f} g")
    assert abs(db[worst]) <= 1.5, f"{db[worst]:+.2f} dB at {freqs[worst]:.4g} Hz"


def test_synthesized_pulse_ends_at_rest(synthesized_pulse):
    t, a = synthesized_pulse
    along = a @ (np.asarray(DIRECTION) / np.linalg.norm(DIRECTION))
    dt = np.diff(t)
    v = np.concatenate([[0.0], np.cumsum((along[1:] + along[:-1]) / 2 * dt)])
    # Displacement exact for an acceleration linear between samples: Δx = v0 dt + (2 a0 + a1) dt²/6.
    dx = v[:-1] * dt + (2 * along[:-1] + along[1:]) * dt**2 / 6
    x = np.concatenate([[0.0], np.cumsum(dx)])
    print(f"final v {v[-1]:.2e} of peak {np.abs(v).max():.3g} m/s, x {x[-1]:.2e} of peak {np.abs(x).max():.3g} m")
    assert abs(v[-1]) < 1e-6 * np.abs(v).max()
    assert abs(x[-1]) < 1e-6 * np.abs(x).max()
    # And it is over: zero after the duration.
    assert not along[t > DURATION + 1e-9].any()
