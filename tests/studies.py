"""What test_study.py and test_optimize.py share: bumper_study importable from study/ (also in
the processes they start), a study file written around an FMU, and the check that a bad file is
refused with a message naming its line."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))

from bumper_study import StudyError, load_study  # noqa: E402

#: the environment of every process started here: study/ importable even when not installed
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "study"), os.environ.get("PYTHONPATH", "")])}


def write_study(folder: Path, fmu: Path, body: str, name: str = "study.toml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(f'[study]\nfmu = "{fmu}"\n' + body)
    return path


def assert_refused_naming_the_line(path: Path, needle: str, words: list[str], what: str) -> None:
    """load_study(path) raises a StudyError whose message names `path:line` (the first line
    holding `needle`) and contains each of `words`."""
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if needle in text)
    with pytest.raises(StudyError) as error:
        load_study(path)
    message = str(error.value)
    assert f"{path}:{line}:" in message, f"{what}: expected line {line} in:\n{message}\n---\n" + "\n".join(
        f"{i:3} {s}" for i, s in enumerate(path.read_text().splitlines(), 1))
    for word in words:
        assert word in message, f"{what}: {word!r} not in:\n{message}"
