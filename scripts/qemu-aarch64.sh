#!/usr/bin/env bash
# Runs an aarch64 Linux program under qemu-user with Debian's aarch64 glibc as its root (the
# target runner for aarch64-unknown-linux-gnu in scripts/cross_test.sh, and
# tests/test_platforms.py):
#
#   scripts/qemu-aarch64.sh PROGRAM [ARGS...]
set -euo pipefail
exec qemu-aarch64 -L /usr/aarch64-linux-gnu "$@"
