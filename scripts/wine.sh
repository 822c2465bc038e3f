#!/usr/bin/env bash
# Runs a Windows program under Wine the way the tests do (cargo's target runner for
# x86_64-pc-windows-gnu in scripts/cross_test.sh, and tests/test_platforms.py):
#
#   scripts/wine.sh PROGRAM.exe [ARGS...]
#
# A 64-bit prefix of its own under <target>/wine/prefix (made on first use; no Mono or Gecko),
# no Wine debug output, and on WINEPATH the test-only bcryptprimitives.dll built from
# tests/platforms/bcryptprimitives_shim.c: Debian's Wine 8 lacks that DLL, from which Rust's std
# imports ProcessPrng (Windows 10 and later have it). The shim never goes into an FMU.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-${root}/target}"
[[ "${target}" = /* ]] || target="${root}/${target}"
dir="${target}/wine"
shim="${dir}/bcryptprimitives.dll"
source="${root}/tests/platforms/bcryptprimitives_shim.c"
if [[ ! -f "${shim}" || "${source}" -nt "${shim}" ]]; then
    mkdir -p "${dir}"
    x86_64-w64-mingw32-gcc -O2 -Wall -shared -o "${shim}.partial" "${source}"
    mv "${shim}.partial" "${shim}"
fi
export WINEPREFIX="${dir}/prefix" WINEARCH=win64 WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
# Wine's drive Z: is the Unix root.
export WINEPATH="Z:${dir//\//\\}"
exec wine "$@"
