"""Two-way coupling: ShockPulse -> Foundation <-> StewartBumper, run in libcosim from the
OspSystemStructure.xml that `cargo xtask ssp` writes (its VariableGroupConnections resolved through
the FMUs' OspModelDescriptions) and in fmpy's SSP master (BumperOnDeck.ssp), against the
monolithic solution of the same coupled equations in numpy/scipy (tests/coupled.py: the paper's
linear bumper from its matrices, built from the paper's data, and the deck, integrated together).

Both masters exchange values at communication points only (the bumper's force reaches the deck one
step late), so their error is that of the coupling: the peak load acceleration and the peak
foundation force within 1 % at 10 µs, and the error falls as the step halves (10, 5, 2.5 µs; the
observed order is printed, and the last must exceed 0.7: it tends to one, as a one-step lag gives.
Between 40 and 20 µs the signed error changes sign, so the order is read below 10 µs).
"""

from __future__ import annotations

import pytest

import coupled
import test_ssp

import libcosimpy  # noqa: F401  (pinned in tests/requirements.txt)

STEPS = (1e-5, 5e-6, 2.5e-6)


@pytest.fixture(scope="module")
def reference():
    test_ssp.ssp_path()  # cargo xtask ssp: OspSystemStructure.xml and BumperOnDeck.ssp
    return coupled.monolithic_peaks()


@pytest.mark.parametrize("master", ("libcosim", "fmpy"))
def test_coupled_peaks_match_the_monolithic_solution(master, reference):
    run = coupled.libcosim_peaks if master == "libcosim" else coupled.fmpy_peaks
    load_errors, force_errors = [], []
    for step in STEPS:
        got = run(step)
        e_load, e_force = coupled.relative_errors(got, reference)
        load_errors.append(e_load)
        force_errors.append(e_force)
        print(f"{master} at {step * 1e6:.1f} us: peak |load.a.z| {got.load_a:.6g} m/s2 (monolithic "
              f"{reference.load_a:.6g}, error {e_load:.3e}), peak |base.F| {got.base_f:.6g} N "
              f"(monolithic {reference.base_f:.6g}, error {e_force:.3e})")
    print(f"{master}: observed order, load {coupled.order(load_errors)}, force {coupled.order(force_errors)}")
    assert load_errors[0] < 0.01 and force_errors[0] < 0.01  # at 10 µs
    for errors in (load_errors, force_errors):
        assert errors[0] > errors[1] > errors[2]
        assert coupled.order(errors)[-1] > 0.7


def test_the_deck_changes_the_shock():
    """The interaction itself, in the monolithic model: the compliant deck's load peak differs
    from the rigid deck's by far more than the coupling error (so the two-way system is needed)."""
    compliant = coupled.monolithic_peaks()
    rigid = coupled.monolithic_peaks(rigid=True)
    print(f"peak |load.a.z|: compliant deck {compliant.load_a:.6g} m/s2, rigid deck {rigid.load_a:.6g} m/s2")
    assert abs(compliant.load_a - rigid.load_a) / rigid.load_a > 0.05
