#!/usr/bin/env bash
# Leak check of the FMU through its C ABI (issue 4 item 4): builds the cdylib and the
# lifecycle_cycles driver in release, runs 1,000 instantiate/initialize/step/get-state/
# serialize/free cycles (and as many model-exchange cycles) through FMI 2 and FMI 3 under
# valgrind memcheck, and fails unless
# valgrind reports 0 bytes definitely and indirectly lost (and no memory errors).
#
#   scripts/valgrind.sh [cycles]        (default 1000)
set -euo pipefail
cd "$(dirname "$0")/.."

cycles="${1:-1000}"
if ! command -v valgrind >/dev/null 2>&1; then
    echo "valgrind.sh: valgrind is not installed (apt-get install valgrind)" >&2
    exit 2
fi

cargo build --release -p stewart-bumper --lib --example lifecycle_cycles
target_dir="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')"
driver="$target_dir/release/examples/lifecycle_cycles"
lib="$target_dir/release/libstewart_bumper.so"
[[ -f "$lib" ]] || { echo "valgrind.sh: $lib was not built" >&2; exit 1; }

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
STEWART_BUMPER_SO="$lib" valgrind --leak-check=full --errors-for-leak-kinds=definite,indirect \
    --error-exitcode=1 --log-file="$log" "$driver" "$cycles" || status=$?

echo "---- valgrind LEAK SUMMARY ($cycles cycles per API) ----"
sed -n '/LEAK SUMMARY/,/suppressed:/p' "$log" | sed 's/^==[0-9]*== //'
grep -E 'ERROR SUMMARY' "$log" | sed 's/^==[0-9]*== //'

if [[ $status -ne 0 ]]; then
    echo "valgrind.sh: valgrind exited with $status; full log:" >&2
    cat "$log" >&2
    exit 1
fi
# With no leak at all valgrind prints "All heap blocks were freed" instead of a summary.
if ! grep -q 'All heap blocks were freed' "$log"; then
    grep -q 'definitely lost: 0 bytes' "$log" || { echo "valgrind.sh: memory definitely lost" >&2; exit 1; }
    grep -q 'indirectly lost: 0 bytes' "$log" || { echo "valgrind.sh: memory indirectly lost" >&2; exit 1; }
fi
echo "valgrind.sh: OK: 0 bytes definitely and indirectly lost"
