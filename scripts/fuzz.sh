#!/usr/bin/env bash
# Runs every libFuzzer target of a `fuzz` build for a bounded time, then replays the regression
# fixtures. Usage: scripts/fuzz.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
#
# Each target starts from its seed corpus (fuzz/corpus/<target>/, read only) plus what earlier runs
# found (BUILD_DIR/fuzz-work/<target>/, grown in place); crashes, leaks, timeouts and out-of-memory
# inputs land in BUILD_DIR/fuzz-artifacts/<target>/. Exits non-zero when any target failed.
set -euo pipefail
cd "$(dirname "$0")/.."

build=${1:?usage: scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]}
seconds=${2:?usage: scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    for dir in fuzz/corpus/*/; do
        targets+=("$(basename "$dir")")
    done
fi

# A dictionary per target: the reader's own, or all of them for targets reading every format.
dictionary_for() {
    local format=${1#fuzz_}
    if [ -f "fuzz/dict/$format.dict" ]; then
        echo "fuzz/dict/$format.dict"
    elif [ "$1" = fuzz_pipeline ]; then
        cat fuzz/dict/{obj,ply,off,stl}.dict > "$build/fuzz-work/pipeline.dict"
        echo "$build/fuzz-work/pipeline.dict"
    fi
}

# Regression fixtures are named <anything>.<format>; the reader target of that format replays them.
regressions_for() {
    local format=${1#fuzz_}
    find tests/data/io/regressions -maxdepth 1 -type f -name "*.$format" 2>/dev/null | sort
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
mkdir -p "$build/fuzz-work"
for target in "${targets[@]}"; do
    binary="$build/fuzz/$target"
    if [ ! -x "$binary" ]; then
        echo "fuzz: $binary not built" >&2
        failed+=("$target")
        continue
    fi
    work="$build/fuzz-work/$target"
    artifacts="$build/fuzz-artifacts/$target"
    mkdir -p "$work" "$artifacts"
    options=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
             -artifact_prefix="$artifacts/")
    [ "$target" = fuzz_pipeline ] && options+=(-max_len=8192) || options+=(-max_len=16384)
    dictionary=$(dictionary_for "$target")
    [ -n "$dictionary" ] && options+=(-dict="$dictionary")
    log="$build/fuzz-work/$target.log"
    start=$(date +%s)
    status=0
    "$binary" "${options[@]}" "$work" "fuzz/corpus/$target" >"$log" 2>&1 || status=$?
    mapfile -t fixtures < <(regressions_for "$target")
    if [ $status -eq 0 ] && [ ${#fixtures[@]} -gt 0 ]; then
        "$binary" "${fixtures[@]}" >>"$log" 2>&1 || status=$?
    fi
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    coverage=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
    echo "fuzz: $target: $runs runs in $(( $(date +%s) - start )) s, coverage $coverage," \
         "${#fixtures[@]} regression fixtures, $( [ $status -eq 0 ] && echo ok || echo FAILED)"
    if [ $status -ne 0 ]; then
        failed+=("$target")
        grep -E 'ERROR|invariant violated|SUMMARY|Test unit written' "$log" | head -20 >&2 || true
        echo "fuzz: full log in $log" >&2
    fi
done

if [ ${#failed[@]} -gt 0 ]; then
    echo "fuzz: failed: ${failed[*]} (inputs in $build/fuzz-artifacts/)" >&2
    exit 1
fi
echo "fuzz: all ${#targets[@]} targets ran ${seconds} s each without a failure"
