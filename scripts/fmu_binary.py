"""Extracts one platform's binary of a packaged FMU and prints its path.

    python scripts/fmu_binary.py FMU PLATFORM

FMU is a file name under <target>/fmu/ (e.g. StewartBumper-fmi3.fmu), PLATFORM its folder
under binaries/ (e.g. x86_64-linux); the binary is written to
<target>/cross/<platform>/<model>.<extension> (<target> is $CARGO_TARGET_DIR or target/).
Used by scripts/test.sh and scripts/cross_test.sh to test the very file that ships.
"""

import os
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    fmu_name, platform = sys.argv[1:]
    target = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target")
    if not target.is_absolute():
        target = ROOT / target
    fmu = target / "fmu" / fmu_name
    if not fmu.is_file():
        sys.exit(f"fmu_binary.py: {fmu} is missing: run cargo xtask fmu first")
    with zipfile.ZipFile(fmu) as archive:
        members = [n for n in archive.namelist() if n.startswith(f"binaries/{platform}/") and not n.endswith("/")]
        if len(members) != 1:
            sys.exit(f"fmu_binary.py: {fmu_name} has no single binary for {platform} ({members})")
        out = target / "cross" / platform / Path(members[0]).name
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(out.name + ".partial")
        partial.write_bytes(archive.read(members[0]))
        partial.replace(out)
    print(out)


if __name__ == "__main__":
    main()
