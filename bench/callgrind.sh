#!/usr/bin/env bash
# Instruction counts of one communication step (BENCHMARKS.md, "Instruction counts"):
# fmi2SetReal + fmi2DoStep + fmi2GetReal through the FMU's C ABI for each solver.method, one
# step of the fair and the naive C RK4 loops, and one fmi2SetReal or fmi2GetReal alone, counted by valgrind's callgrind (exact and
# free of the machine's load). Each is run for N1 and N2 steps; per step = (I(N2) - I(N1)) /
# (N2 - N1), so that loading, instantiating and the input's setup cancel.
#
#   bench/callgrind.sh            # from the repository root; N1=2000, N2=6000 (about 1 min)
#   N1=2000 N2=10000 bench/callgrind.sh
set -euo pipefail
cd "$(dirname "$0")/.."
N1=${N1:-2000}
N2=${N2:-6000}
command -v valgrind >/dev/null || { echo "callgrind.sh: valgrind is not installed" >&2; exit 1; }
cargo build --release -q -p stewart-bumper
cargo build --release -q -p stewart-bumper-bench --example dostep_calls
target=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')
driver="$target/release/examples/dostep_calls"
export STEWART_BUMPER_SO="$target/release/libstewart_bumper.so"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

count() { # what steps -> total instructions (Ir) of the whole run
    valgrind --tool=callgrind --callgrind-out-file="$out/$1.$2" "$driver" "$1" "$2" \
        >/dev/null 2>"$out/$1.$2.log" || { cat "$out/$1.$2.log" >&2; exit 1; }
    awk '/^totals:/ {print $2}' "$out/$1.$2"
}

echo "instructions per step (per call for SetReal, GetReal alone), (I(N2) - I(N1)) / (N2 - N1), N1 = $N1, N2 = $N2 (valgrind $(valgrind --version | sed 's/valgrind-//'))"
declare -A per
for what in c-fair c-naive rk4 dopri45 exact rk4-lean exact-lean set get; do
    i1=$(count "$what" "$N1")
    i2=$(count "$what" "$N2")
    per[$what]=$(( (i2 - i1) / (N2 - N1) ))
done
printf '%-26s %8s %14s %14s\n' "" "Ir/call" "/ fair C loop" "/ naive C loop"
for what in c-fair c-naive rk4 dopri45 exact rk4-lean exact-lean set get; do
    case $what in
        c-*) label="C RK4 loop, ${what#c-}" ;;
        *-lean) label="doStep, ${what%-lean}, lean" ;;
        set) label="one fmi2SetReal alone" ;;
        get) label="one fmi2GetReal alone" ;;
        *) label="doStep, $what" ;;
    esac
    awk -v l="$label" -v p="${per[$what]}" -v f="${per[c-fair]}" -v n="${per[c-naive]}" \
        'BEGIN { printf "%-26s %8d %14.3f %14.3f\n", l, p, p / f, p / n }'
done
