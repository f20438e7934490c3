#!/usr/bin/env bash
# Runs every libFuzzer target of a `fuzz` build for a bounded time, then replays the regression
# fixtures. Usage: scripts/fuzz.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
#
# Each target starts from its seed corpus (fuzz/corpus/<target>/, read only) plus what earlier runs
# found (BUILD_DIR/fuzz-work/<target>/, grown in place). It runs in libFuzzer's fork mode, so that
# it goes on after a failure, with FUZZ_JOBS worker processes (default: every core; a target is one
# thread, so one worker would leave the other cores idle for the whole run); every failing input
# lands in BUILD_DIR/fuzz-artifacts/<target>/ and is replayed to classify it. A failure listed in
# fuzz/known_failures.txt (a bug being fixed elsewhere) is reported; anything else (a new invariant
# violation, an ASan/UBSan report, a timeout, running out of memory, a leak, a regression fixture
# failing again) makes the script exit non-zero.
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

# A dictionary per target: its own, or all the mesh ones for the pipeline.
dictionary_for() {
    local name=${1#fuzz_}
    if [ -f "fuzz/dict/$name.dict" ]; then
        echo "fuzz/dict/$name.dict"
    elif [ "$1" = fuzz_pipeline ]; then
        cat fuzz/dict/{obj,ply,off,stl}.dict > "$build/fuzz-work/pipeline.dict"
        echo "$build/fuzz-work/pipeline.dict"
    fi
}

# Regression fixtures are named <anything>.<target without fuzz_>, e.g. huge.obj, cut.pipeline.
regressions_for() {
    find tests/data/io/regressions -maxdepth 1 -type f -name "*.${1#fuzz_}" 2>/dev/null | sort
}

# The known-failure line (target, message, reason) whose message the replayed output contains.
known_failure() {
    local target=$1 output=$2 known_target message reason
    while IFS=$'\t' read -r known_target message reason; do
        case "$known_target" in ''|'#'*) continue ;; esac
        if [ "$known_target" = "$target" ] && grep -qF -- "$message" <<<"$output"; then
            echo "$message ($reason)"
            return 0
        fi
    done < fuzz/known_failures.txt
    return 1
}

jobs=${FUZZ_JOBS:-$(nproc)}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/sanitizers/ubsan.supp}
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
    options=(-fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1
             -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts/")
    [ "$target" = fuzz_pipeline ] && options+=(-max_len=8192) || options+=(-max_len=16384)
    dictionary=$(dictionary_for "$target")
    [ -n "$dictionary" ] && options+=(-dict="$dictionary")
    log="$build/fuzz-work/$target.log"
    start=$(date +%s)
    marker="$build/fuzz-work/$target.start"
    touch "$marker"
    status=0
    "$binary" "${options[@]}" "$work" "fuzz/corpus/$target" >"$log" 2>&1 || status=$?
    elapsed=$(( $(date +%s) - start ))
    runs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
    coverage=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || true)
    problems=()
    mapfile -t saved < <(find "$artifacts" -type f -newer "$marker" | sort)
    # In fork mode libFuzzer exits non-zero after any (even ignored) failure: those are classified
    # below; a non-zero exit without a saved input is a problem of its own.
    [ $status -ne 0 ] && [ ${#saved[@]} -eq 0 ] && problems+=("libFuzzer exited with $status")

    # Classify the inputs this run saved: crashes by their replayed message, the rest always fatal.
    known=0
    declare -A known_reasons=()
    for artifact in "${saved[@]}"; do
        replay=$("$binary" "$artifact" 2>&1 || true)
        case "$(basename "$artifact")" in
            crash-*)
                if reason=$(known_failure "$target" "$replay"); then
                    known=$((known + 1))
                    known_reasons[$reason]=$(( ${known_reasons[$reason]:-0} + 1 ))
                    continue
                fi
                ;;
        esac
        problems+=("$(grep -m1 -E 'invariant violated|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error' <<<"$replay" || echo "failure") ($artifact)")
    done

    for reason in "${!known_reasons[@]}"; do
        echo "fuzz: $target: known failure, ${known_reasons[$reason]} inputs: $reason"
    done
    unset known_reasons

    mapfile -t fixtures < <(regressions_for "$target")
    if [ ${#fixtures[@]} -gt 0 ] && ! "$binary" "${fixtures[@]}" >>"$log" 2>&1; then
        problems+=("a regression fixture fails again (see $log)")
    fi
    echo "fuzz: $target: ${runs:-?} runs in ${elapsed} s, coverage ${coverage:-?}," \
         "${#fixtures[@]} regression fixtures, $known known failures, ${#problems[@]} new problems"
    if [ ${#problems[@]} -gt 0 ]; then
        failed+=("$target")
        printf 'fuzz: %s: %s\n' "$target" "${problems[@]}" >&2
        echo "fuzz: full log in $log" >&2
    fi
done

if [ ${#failed[@]} -gt 0 ]; then
    echo "fuzz: failed: ${failed[*]} (inputs in $build/fuzz-artifacts/)" >&2
    exit 1
fi
echo "fuzz: all ${#targets[@]} targets ran ${seconds} s each on $jobs workers without a new problem"
