#!/usr/bin/env bash
# The Rust C-ABI test suite (fmu/tests/ffi_*: lifecycle, the misuse table, setters and
# derivatives, FMU states, threads, model exchange, large motion, free twice, and the random
# API sequences) on the binaries the FMUs ship for other platforms, each run on an emulator of
# its platform through cargo's target runner:
#
#   scripts/cross_test.sh windows    the x86_64-windows DLL under Wine (scripts/wine.sh), every
#                                    ffi_* test
#   scripts/cross_test.sh aarch64    the aarch64-linux .so under qemu-user (scripts/qemu-aarch64.sh),
#                                    every ffi_* test but ffi_random (200,000 random calls take
#                                    two minutes under qemu; it runs natively and under Wine)
#
# The binary tested is the one in target/fmu/StewartBumper-fmi3.fmu (`cargo xtask fmu` first),
# extracted by scripts/fmu_binary.py and loaded by the tests through STEWART_BUMPER_SO; the FMI 2 FMU's win64 binary is
# the same file (tests/test_platforms.py checks that). The test programs are built for the
# platform with the same linker as the shipped binary (mingw-w64; zig at glibc 2.17), so they
# share its dependencies' build.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$(pwd)"
# ziglang and cargo-zigbuild are in the project's venv (scripts/test.sh installs them).
export PATH="${root}/.venv/bin:${PATH}"

windows() {
    local dll
    dll=$(python3 scripts/fmu_binary.py StewartBumper-fmi3.fmu x86_64-windows)
    # Wine maps the Unix root to drive Z:.
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUNNER="${root}/scripts/wine.sh" \
        STEWART_BUMPER_SO="Z:${dll//\//\\}" \
        cargo test --release -p stewart-bumper --target x86_64-pc-windows-gnu --test 'ffi_*'
}

aarch64() {
    local so
    so=$(python3 scripts/fmu_binary.py StewartBumper-fmi3.fmu aarch64-linux)
    local tests=() file name
    for file in fmu/tests/ffi_*.rs; do
        name=$(basename "${file}" .rs)
        [[ "${name}" = ffi_random ]] || tests+=(--test "${name}")
    done
    CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="${root}/scripts/qemu-aarch64.sh" \
        STEWART_BUMPER_SO="${so}" \
        cargo-zigbuild test --release -p stewart-bumper --target aarch64-unknown-linux-gnu.2.17 "${tests[@]}"
}

case "${1:-}" in
    windows) windows ;;
    aarch64) aarch64 ;;
    *) echo "usage: scripts/cross_test.sh windows|aarch64" >&2; exit 2 ;;
esac
