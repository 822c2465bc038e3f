#!/usr/bin/env bash
# Every figure of BENCHMARKS.md's sections 1-3 in one command: the criterion benches (with
# their interleaved ratios against the fair C baseline) and the callgrind instruction counts.
# The output is also written to target/bench/measure.txt. About 8 minutes on 2 idle cores.
#
#   bench/measure.sh
set -euo pipefail
cd "$(dirname "$0")/.."
target=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')
mkdir -p "$target/bench"
log="$target/bench/measure.txt"
{
    echo "# bench/measure.sh, $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD), load average $(cut -d' ' -f1-3 /proc/loadavg)"
    cargo build --release -q -p stewart-bumper
    cargo bench -q -p stewart-bumper-bench --bench solvers
    cargo bench -q -p stewart-bumper-bench --bench dostep
    bench/callgrind.sh
    echo "# load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
} 2>&1 | tee "$log"
echo "written: $log"
