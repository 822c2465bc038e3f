"""Every example script runs headless and writes its plot (issue: runnable examples with plots).

The examples are what users copy; running them here keeps them working. Each is run as a user
would (`python examples/<name>.py`) with matplotlib's Agg backend, and must exit 0 and write its
PNG under target/examples/.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, target_dir

EXAMPLES = {
    "paper_impacts_fmpy.py": "paper_impacts.png",
    "stiffness_damping_study.py": "stiffness_damping_study.png",
    "replay_record.py": "replay_record.png",
    "ssp_libcosim.py": "ssp_libcosim.png",
    "naval_shock_spectrum.py": "naval_shock_spectrum.png",
    "model_exchange_end_stops.py": "model_exchange_end_stops.png",
    "two_way_deck.py": "two_way_deck.png",
}


@pytest.mark.parametrize("script", sorted(EXAMPLES))
def test_example_runs_and_plots(script, fmu2_path):
    png = target_dir() / "examples" / EXAMPLES[script]
    if png.exists():
        png.unlink()
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run(
        [sys.executable, str(ROOT / "examples" / script)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, f"{script} failed:\n{run.stdout}\n{run.stderr}"
    assert png.is_file() and png.stat().st_size > 10_000, f"{script} did not write {png}"
    # A PNG, not an empty figure: the file starts with the PNG signature.
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
