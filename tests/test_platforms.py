"""The binaries every FMU ships, platform by platform: read as files with LIEF (an ELF, PE and
Mach-O parser independent of the tools that built them), and run where this machine can run
them: x86_64 Linux natively, x86_64 Windows under Wine, aarch64 Linux under qemu-user. macOS
binaries are built but cannot be run here: they are checked as files only.

What is checked, for each of the six FMUs (StewartBumper, ShockPulse and Foundation, FMI 2 and
FMI 3):

- every platform folder is there (FMI 2: linux64, win64, darwin64; FMI 3: x86_64-linux,
  aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin), and the FMI 2 binaries are the
  FMI 3 ones (darwin64 the universal binary of the two macOS slices);
- exports: exactly the functions the FMI 2.0 and 3.0 headers declare (read from the standard's
  headers that fmpy ships), nothing of Rust's internals;
- dependencies: Linux only glibc's libraries and libgcc_s, at glibc symbol versions <= 2.17;
  Windows only system DLLs (no mingw runtime); macOS only libSystem;
- macOS: the minimum OS version (10.12 for x86_64, 11.0 for arm64) and on arm64 an ad-hoc code
  signature whose page hashes match the file (so nothing touched it after the link);
- fmpy validates the FMU with no problem and `fmpy info` lists its platforms;
- a C host (tests/platforms/impact_host.c, built here for each platform) runs the paper's
  vertical impact (Table 3) through fmi2DoStep or fmi3DoStep on every runnable binary: the peak
  load acceleration of each platform equals the x86_64 Linux binary's to 1e-12 relative (and
  the ShockPulse's peak equals the closed form kappa p1 g_n of eq. 21-22, and the Foundation's
  peak deck acceleration under that hull acceleration the exact held solution of its equation,
  computed here).
"""

from __future__ import annotations

import hashlib
import math
import re
import shutil
import struct
import subprocess
import sys
import zipfile
from functools import lru_cache
from pathlib import Path

import fmpy
import lief
import pytest
from fmpy.validation import validate_fmu

import pulses
from conftest import ROOT, fmu_dir, target_dir

lief.logging.disable()

MODELS = ("StewartBumper", "ShockPulse", "Foundation")
#: the input the C host drives with the impact and the output whose peak it prints, per model
IMPACT_PORTS = {"StewartBumper": ("base.a.z", "load.a.z"), "ShockPulse": (None, "a.z"),
                "Foundation": ("hull.a.z", "deck.a.z")}
VERSIONS = ("fmi2", "fmi3")

#: FMI 3 platform tuple -> (file extension, FMI 2 folder or None)
FMI3_PLATFORMS = {
    "x86_64-linux": ("so", "linux64"),
    "aarch64-linux": ("so", None),
    "x86_64-windows": ("dll", "win64"),
    "x86_64-darwin": ("dylib", None),
    "aarch64-darwin": ("dylib", None),
}
#: FMI 2 folder -> file extension (darwin64: universal, both macOS architectures)
FMI2_PLATFORMS = {"linux64": "so", "win64": "dll", "darwin64": "dylib"}

#: minimum macOS per Mach-O CPU type (x86_64, arm64)
MACHO_CPU_X86_64 = 0x01000007
MACHO_CPU_ARM64 = 0x0100000C
MINIMUM_MACOS = {MACHO_CPU_X86_64: [10, 12, 0], MACHO_CPU_ARM64: [11, 0, 0]}

#: the glibc whose symbol versions the Linux binaries may need at most
GLIBC_BASELINE = (2, 17)
LINUX_LIBRARIES = {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1",
                   "libgcc_s.so.1", "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}
#: DLLs every Windows 10 and later has (lower case)
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll",
                       "advapi32.dll", "bcrypt.dll", "bcryptprimitives.dll", "user32.dll"}


def fmu_path(model: str, version: str) -> Path:
    path = fmu_dir() / f"{model}-{version}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo xtask fmu` first")
    return path


@lru_cache(maxsize=None)
def binaries(model: str, version: str) -> dict[str, bytes]:
    """Folder -> bytes of every binary in the FMU."""
    with zipfile.ZipFile(fmu_path(model, version)) as archive:
        out = {}
        for name in archive.namelist():
            parts = name.split("/")
            if len(parts) == 3 and parts[0] == "binaries" and parts[2]:
                out[parts[1]] = archive.read(name)
        return out


def all_binaries():
    return [(m, v, folder) for m in MODELS for v in VERSIONS
            for folder in (FMI2_PLATFORMS if v == "fmi2" else FMI3_PLATFORMS)]


@lru_cache(maxsize=None)
def fmi_functions() -> frozenset[str]:
    """Every function the FMI 2.0 and 3.0 headers declare (fmpy ships the standard's headers)."""
    headers = Path(fmpy.__file__).parent / "c-code"
    names = set()
    for header, prefix in (("fmi2Functions.h", "fmi2"), ("fmi3Functions.h", "fmi3")):
        text = (headers / header).read_text()
        found = re.findall(rf"^#define ({prefix}\w+)\s+{prefix}FullName\(\1\)", text, re.M)
        assert found, header
        names |= set(found)
    return frozenset(names)


# ---- layout -------------------------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_every_platform_ships(model):
    for version, expected in (("fmi2", FMI2_PLATFORMS), ("fmi3", FMI3_PLATFORMS)):
        with zipfile.ZipFile(fmu_path(model, version)) as archive:
            names = [n for n in archive.namelist() if n.startswith("binaries/") and not n.endswith("/")]
            for name in names:
                info = archive.getinfo(name)
                assert (info.external_attr >> 16) & 0o111, f"{name} is not executable"
        wanted = {f"binaries/{folder}/{model}.{ext if version == 'fmi2' else ext[0]}"
                  for folder, ext in expected.items()}
        assert set(names) == wanted, (version, sorted(names))
    fmi2, fmi3 = binaries(model, "fmi2"), binaries(model, "fmi3")
    for platform, (_, folder) in FMI3_PLATFORMS.items():
        if folder:
            assert fmi2[folder] == fmi3[platform], f"{folder} differs from {platform}"
    slices = dict(macho_slices(fmi2["darwin64"]))
    assert slices == {MACHO_CPU_X86_64: fmi3["x86_64-darwin"], MACHO_CPU_ARM64: fmi3["aarch64-darwin"]}


def test_fmus_stay_small():
    """Debug information is stripped: each FMU is a few megabytes (README, Platforms)."""
    for model in MODELS:
        for version in VERSIONS:
            size = fmu_path(model, version).stat().st_size
            assert size < 4_000_000, (model, version, size)
            for folder, data in binaries(model, version).items():
                assert len(data) < 2_500_000 * (2 if folder == "darwin64" else 1), (model, folder, len(data))


@pytest.mark.parametrize("model,version", [(m, v) for m in MODELS for v in VERSIONS])
def test_fmpy_validates_and_lists_the_platforms(model, version):
    path = fmu_path(model, version)
    assert validate_fmu(str(path)) == []
    # fmpy 0.3.32 names the x86_64 platforms (and any macOS folder) only; the aarch64 ones it
    # does not know are checked by the layout test above.
    assert fmpy.supported_platforms(str(path)) == ["darwin64", "linux64", "win64"]
    # The `fmpy` command a user runs, from the venv of this Python.
    fmpy_cli = Path(sys.executable).parent / "fmpy"
    info = subprocess.run([str(fmpy_cli), "info", str(path)], check=True, capture_output=True, text=True).stdout
    platforms = re.search(r"^\s*Platforms\s+(.+)$", info, re.M)
    assert platforms and platforms.group(1).split(", ") == ["darwin64", "linux64", "win64"], info


# ---- exports and dependencies ---------------------------------------------------------------

def macho_slices(data: bytes):
    """(cputype, bytes) of each architecture of a thin or universal Mach-O."""
    if struct.unpack_from(">I", data, 0)[0] == 0xCAFEBABE:
        count = struct.unpack_from(">I", data, 4)[0]
        for i in range(count):
            cpu, _, offset, size, _ = struct.unpack_from(">iiIII", data, 8 + 20 * i)
            yield cpu & 0xFFFFFFFF, data[offset:offset + size]
    else:
        yield struct.unpack_from("<I", data, 4)[0], data


def parsed(data: bytes, kind: str):
    if kind == "so":
        return [lief.ELF.parse(list(data))]
    if kind == "dll":
        return [lief.PE.parse(list(data))]
    return [lief.MachO.parse(list(s)).at(0) for _, s in macho_slices(data)]


def exports(binary, kind: str) -> set[str]:
    if kind == "so":
        return {s.name for s in binary.dynamic_symbols if s.exported}
    if kind == "dll":
        return {e.name for e in binary.get_export().entries}
    return {s.name[1:] if s.name.startswith("_") else s.name for s in binary.exported_symbols}


def kind_of(folder: str) -> str:
    return FMI2_PLATFORMS.get(folder) or FMI3_PLATFORMS[folder][0]


@pytest.mark.parametrize("model,version,folder", all_binaries())
def test_exports_are_exactly_the_fmi_functions(model, version, folder):
    kind = kind_of(folder)
    for binary in parsed(binaries(model, version)[folder], kind):
        assert exports(binary, kind) == fmi_functions()
    assert sum(n.startswith("fmi2") for n in fmi_functions()) == 44
    assert sum(n.startswith("fmi3") for n in fmi_functions()) == 75


def glibc_version(name: str) -> tuple[int, ...]:
    return tuple(int(x) for x in name.removeprefix("GLIBC_").split("."))


@pytest.mark.parametrize("model,version,folder", all_binaries())
def test_dependencies_are_system_libraries_only(model, version, folder):
    kind = kind_of(folder)
    for binary in parsed(binaries(model, version)[folder], kind):
        if kind == "so":
            assert set(binary.libraries) <= LINUX_LIBRARIES, binary.libraries
            needed = [a.name for r in binary.symbols_version_requirement for a in r.get_auxiliary_symbols()]
            glibc = [n for n in needed if n.startswith("GLIBC_") and n != "GLIBC_PRIVATE"]
            assert glibc, "no glibc symbol versions at all"
            assert max(map(glibc_version, glibc)) <= GLIBC_BASELINE, sorted(set(glibc))
        elif kind == "dll":
            imports = {i.name.lower() for i in binary.imports}
            system = {d for d in imports if d in WINDOWS_SYSTEM_DLLS or d.startswith("api-ms-win-")}
            assert imports == system, f"not system DLLs: {sorted(imports - system)}"
        else:
            identity = binary.get(lief.MachO.LoadCommand.TYPE.ID_DYLIB)
            assert identity.name == f"@rpath/{model}.dylib"
            loaded = [lib.name for lib in binary.libraries if lib.command != lief.MachO.LoadCommand.TYPE.ID_DYLIB]
            assert loaded == ["/usr/lib/libSystem.B.dylib"]


# ---- macOS: minimum version and signature -------------------------------------------------

def code_directory(slice_data: bytes):
    """The CodeDirectory of a Mach-O slice's LC_CODE_SIGNATURE: (flags, page size, code limit,
    page hashes, hash size, hash type), or None if the slice is not signed."""
    ncmds = struct.unpack_from("<I", slice_data, 16)[0]
    offset = 32  # mach_header_64
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", slice_data, offset)
        if cmd == 0x1D:  # LC_CODE_SIGNATURE
            data_offset, data_size = struct.unpack_from("<II", slice_data, offset + 8)
            blob = slice_data[data_offset:data_offset + data_size]
            magic, _, count = struct.unpack_from(">III", blob, 0)
            assert magic == 0xFADE0CC0, "not an embedded signature"
            for i in range(count):
                slot, blob_offset = struct.unpack_from(">II", blob, 12 + 8 * i)
                if slot == 0:  # CSSLOT_CODEDIRECTORY
                    cd = blob[blob_offset:]
                    (magic, _, _, flags, hash_offset, _, _, n_code, limit, hash_size, hash_type, _,
                     page_log2) = struct.unpack_from(">IIIIIIIIIBBBB", cd, 0)
                    assert magic == 0xFADE0C02
                    hashes = [cd[hash_offset + k * hash_size:hash_offset + (k + 1) * hash_size]
                              for k in range(n_code)]
                    return flags, 1 << page_log2, limit, hashes, hash_type, data_offset
        offset += size
    return None


@pytest.mark.parametrize("model", MODELS)
def test_macos_minimum_version_and_ad_hoc_signature(model):
    fmi3 = binaries(model, "fmi3")
    universal = binaries(model, "fmi2")["darwin64"]
    for data in (fmi3["x86_64-darwin"], fmi3["aarch64-darwin"], universal):
        for cpu, slice_data in macho_slices(data):
            binary = lief.MachO.parse(list(slice_data)).at(0)
            # Before macOS 10.14 the minimum is stated by LC_VERSION_MIN_MACOSX (the dyld of
            # 10.12 and 10.13 does not read LC_BUILD_VERSION), from 10.14 on by LC_BUILD_VERSION.
            if binary.build_version is not None:
                assert binary.build_version.platform == lief.MachO.BuildVersion.PLATFORMS.MACOS
                minimum = list(binary.build_version.minos)
            else:
                minimum = list(binary.version_min.version)
            assert minimum == MINIMUM_MACOS[cpu], (cpu, minimum)
            # Apple silicon loads no unsigned code; the x86_64 slice is signed ad hoc too.
            signature = code_directory(slice_data)
            assert signature is not None, f"the {cpu:#x} slice is not signed"
            flags, page, limit, hashes, hash_type, signature_offset = signature
            assert flags & 0x2, "not an ad-hoc signature (CS_ADHOC)"
            assert hash_type == 2, "page hashes are not SHA-256"
            assert limit == signature_offset, "the signature does not cover the whole file"
            for k, want in enumerate(hashes):
                page_bytes = slice_data[k * page:min((k + 1) * page, limit)]
                assert hashlib.sha256(page_bytes).digest()[:len(want)] == want, f"page {k} changed after signing"
            assert len(hashes) == math.ceil(limit / page)


# ---- the binaries run: the vertical impact on every runnable platform -------------------------

RUNNERS = {
    # folder -> (compiler of the C host, how to run a program)
    "x86_64-linux": (["gcc"], []),
    "x86_64-windows": (["x86_64-w64-mingw32-gcc"], [str(ROOT / "scripts" / "wine.sh")]),
    "aarch64-linux": (["aarch64-linux-gnu-gcc"], [str(ROOT / "scripts" / "qemu-aarch64.sh")]),
}


@lru_cache(maxsize=None)
def impact_host(platform: str) -> Path:
    """tests/platforms/impact_host.c built for `platform` in <target>/platforms/."""
    compiler, _ = RUNNERS[platform]
    if shutil.which(compiler[0]) is None:
        pytest.fail(f"{compiler[0]} is missing (scripts/test.sh installs it)")
    out = target_dir() / "platforms" / platform / ("impact_host.exe" if "windows" in platform else "impact_host")
    out.parent.mkdir(parents=True, exist_ok=True)
    source = ROOT / "tests" / "platforms" / "impact_host.c"
    libs = [] if "windows" in platform else ["-ldl"]
    subprocess.run([*compiler, "-O2", "-Wall", "-Wextra", "-Werror", "-std=c11", "-o", str(out), str(source),
                    *libs, "-lm"], check=True)
    return out


def host_path(platform: str, path: Path) -> str:
    """A path as the program on `platform` sees it (Wine maps the Unix root to drive Z:)."""
    return "Z:" + str(path).replace("/", "\\") if "windows" in platform else str(path)


def run_impact(model: str, version: str, platform: str, tmp_path: Path) -> float:
    fmu = fmu_path(model, version)
    md = fmpy.read_model_description(str(fmu))
    token = md.guid if version == "fmi2" else md.instantiationToken
    refs = {v.name: v.valueReference for v in md.modelVariables}
    port_in, port_out = IMPACT_PORTS[model]
    vr_in, vr_out = ("-" if port_in is None else refs[port_in]), refs[port_out]
    unpacked = tmp_path / f"{model}-{version}-{platform}"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(unpacked)
    folder = platform if version == "fmi3" else FMI3_PLATFORMS[platform][1]
    library = unpacked / "binaries" / folder / f"{model}.{FMI3_PLATFORMS[platform][0]}"
    resources = host_path(platform, unpacked / "resources")
    resources = ("file:///" + resources.replace("\\", "/").lstrip("/")) if version == "fmi2" else resources + (
        "\\" if "windows" in platform else "/")
    _, runner = RUNNERS[platform]
    command = [*runner, str(impact_host(platform)), version, host_path(platform, library), token, resources,
               str(vr_in), str(vr_out)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"{' '.join(command)}\n{result.stdout}\n{result.stderr}"
    match = re.fullmatch(r"peak (\S+)\n", result.stdout)
    assert match, result.stdout
    return float(match.group(1))


RUNNABLE = [(m, v, p) for m in MODELS for v in VERSIONS for p in RUNNERS
            if v == "fmi3" or FMI3_PLATFORMS[p][1] is not None]


@pytest.mark.parametrize("model,version,platform", RUNNABLE)
def test_impact_peak_equals_the_linux_binary(model, version, platform, tmp_path):
    peak = run_impact(model, version, platform, tmp_path)
    reference = run_impact(model, version, "x86_64-linux", tmp_path / "reference")
    assert peak == pytest.approx(reference, rel=1e-12, abs=0.0)
    if model == "ShockPulse":
        # The ShockPulse's peak |a.z| is the first half-sine's crest, kappa p1 g_n (eq. 21-22), met
        # by a communication point at t0 + (t1 - t0) / 2 = 3 ms.
        impact = pulses.TABLE3_VERTICAL
        assert peak == pytest.approx(pulses.KAPPA_PAPER * impact.p1 * pulses.G_N, rel=1e-9)
    elif model == "Foundation":
        # The deck (start values: 500 kg, 7e7 N/m, 2e4 N s/m per axis, no equipment force) under
        # the held impact: r'' + (c/m) r' + (k/m) r = -a_h, a_deck = -(k r + c r')/m, stepped
        # exactly (matrix exponential of the augmented system) the 5000 steps of the C host.
        import numpy as np
        from scipy.linalg import expm
        m, k, c, h = 500.0, 7.0e7, 2.0e4, 1e-5
        phi = expm(h * np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, -1.0], [0.0, 0.0, 0.0]]))
        x, reference_peak = np.zeros(2), 0.0
        for n in range(5000):
            a_h = float(pulses.double_half_sine(np.array([n * h]), pulses.TABLE3_VERTICAL)[0])
            x = phi[:2] @ np.array([x[0], x[1], a_h])
            reference_peak = max(reference_peak, abs(-(k * x[0] + c * x[1]) / m))
        assert peak == pytest.approx(reference_peak, rel=1e-9)
    else:
        # The bumper's peak is well below the input's (the isolator works) and far from zero.
        assert 0.01 < peak / (pulses.KAPPA_PAPER * pulses.TABLE3_VERTICAL.p1 * pulses.G_N) < 0.2
