#!/usr/bin/env bash
# The city benchmark of the scheduler (docs/benchmarks.md, "City run"): a synthetic tiled city of
# about 5 M faces in 16 tiles, cut into buildings by its footprints, run with `citylod run` on 1 and
# 2 threads and set against the core alone on the same buildings in a serial loop (bench_city_core).
# A city of 4 such tiles (same tile size and density) shows whether peak memory grows with the
# number of tiles. Prints one line per run and a summary table.
#
# Usage: scripts/bench-city.sh [BUILD_DIR] [EDGE_M]   (defaults: build/release, 0.2 m: 5.27 M building
# faces in 16 tiles, 11.6 M faces in the tiles with the terrain)
# BENCH_CITY_WORK=DIR puts the cities and outputs in DIR instead of out/bench-city;
# BENCH_CITY_ROUNDS=N runs the 1- and 2-thread pair N times (default 3).
# CITYLOD_HUGE_PAGES=0 starts both programs without the huge-page restart (docs/decisions/0004), to
# measure what it gives; compare runs of one series only, the machine drifts between series.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
edge=${2:-0.2}
citylod=$build/tools/citylod
core_loop=$build/bench/bench_city_core
work=${BENCH_CITY_WORK:-out/bench-city}  # another folder for runs side by side
for exe in "$citylod" "$core_loop"; do
    [ -x "$exe" ] || { echo "bench-city: $exe not built (cmake --build $build)" >&2; exit 1; }
done
[ -x /usr/bin/time ] || { echo "bench-city: needs GNU time (apt-get install time)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"

# 60 m tiles of 20 m lots at the same density: 16 tiles, and the first 4 of them as a city of its own.
"$citylod" -q gen --city "$work/city16" --tiles 4x4 --tile-size 60 --edge "$edge" --seed 3
"$citylod" -q gen --city "$work/city4" --tiles 2x2 --tile-size 60 --edge "$edge" --seed 3

# "name seconds peak_rss_mb cpu_seconds" for one command, its output kept in $work/<name>.log. CPU
# time (user + system) is reported besides wall time: other processes on the machine stretch the
# wall time but hardly the CPU time (a busy host's memory, which slows both, shows in neither).
measure() {
    local name=$1
    shift
    /usr/bin/time -f "%e %M %U %S" -o "$work/$name.time" "$@" >"$work/$name.log" 2>&1
    # The last line: GNU time puts "Command exited with non-zero status N" before it on a failure.
    read -r seconds rss_kb user_s sys_s < <(tail -n 1 "$work/$name.time")
    echo "$name $seconds $((rss_kb / 1024)) $(awk -v u="$user_s" -v s="$sys_s" 'BEGIN { printf "%.1f", u + s }')"
}

# The core loop and the 1- and 2-thread runs take turns, BENCH_CITY_ROUNDS times (default 3): on a
# shared VM the speed of memory-heavy work drifts over minutes (the same binary's 1-thread run took
# 69 s and, half an hour later, 90 s), so one triple can be off by 20%; the summary takes the
# median of the rounds' ratios.
rounds=${BENCH_CITY_ROUNDS:-3}
results=()
for city in city16 city4; do
    footprints=$(find "$work/$city" -maxdepth 1 \( -name 'footprints.gpkg' -o -name 'footprints.geojson' \) | sort | head -1)
    config=$work/$city.json
    cat >"$config" <<EOF2
{"input": {"path": "$city"}, "split": {"strategy": "footprints", "footprints": "${footprints#"$work/"}"},
 "output": {"tiles": false}}
EOF2
    for round in $(seq 1 "$rounds"); do
        results+=("$(measure "$city-core-loop-r$round" "$core_loop" "$config")")
        for threads in 1 2; do
            results+=("$(measure "$city-run-t$threads-r$round" "$citylod" -q run "$config" \
                --threads "$threads" --out "$work/$city-out-t$threads-r$round")")
        done
    done
    for round in $(seq 1 "$rounds"); do
        echo "bench-city: $city round $round: core alone: $(grep -o '{.*}' "$work/$city-core-loop-r$round.log")"
    done
done

echo
echo "| run | wall s | CPU s | peak RSS MB |"
echo "|---|---:|---:|---:|"
for line in "${results[@]}"; do
    read -r name seconds rss cpu <<<"$line"
    echo "| $name | $seconds | $cpu | $rss |"
done
for city in city16 city4; do
    faces=$(grep -o '"faces_in": [0-9]*' "$work/$city-core-loop-r1.log" | grep -o '[0-9]*$')
    triples=""
    for round in $(seq 1 "$rounds"); do
        log=$work/$city-core-loop-r$round.log
        # The baseline opens the city and loads each building as the run does; what the run adds
        # is the scheduler: input hashing, the journal, writing the LOD files and the manifest.
        baseline=$(grep -o '"\(open\|load\|core\)_s": [0-9.]*' "$log" | awk '{ s += $2 } END { print s }')
        t1=$(awk '{print $1}' "$work/$city-run-t1-r$round.time")
        t2=$(awk '{print $1}' "$work/$city-run-t2-r$round.time")
        triples="$triples $baseline,$t1,$t2"
        # Where the wall time goes: opening the city (before the manifest's clock starts), the
        # buildings, the city outputs; the speed-up of each phase shows which one holds the
        # whole back.
        for threads in 1 2; do
            wall=$(awk '{print $1}' "$work/$city-run-t$threads-r$round.time")
            python3 - "$work/$city-out-t$threads-r$round/manifest.json" "$wall" "$city" "$threads" "$faces" "$round" <<'PY'
import json, sys
timing = json.load(open(sys.argv[1]))["timing"]
wall, faces = float(sys.argv[2]), int(sys.argv[5])
print(f"bench-city: {sys.argv[3]} t{sys.argv[4]} round {sys.argv[6]}: open {wall - timing['total_s']:.1f} s, "
      f"buildings {timing['buildings_s']:.1f} s, outputs {timing['outputs_s']:.1f} s, "
      f"{faces / wall / 1000:.0f} k faces/s")
PY
        done
    done
    python3 - "$city" $triples <<'PY'
import statistics, sys
city = sys.argv[1]
triples = [tuple(map(float, t.split(","))) for t in sys.argv[2:]]
overheads = [t1 / baseline for baseline, t1, _ in triples]
speedups = [t1 / t2 for _, t1, t2 in triples]
rounds = lambda values, unit: ", ".join(f"{v:.2f}{unit}" for v in values)
print(f"bench-city: {city}: run on 1 thread / (open + load + core loop) per round "
      f"{rounds(overheads, '')}, median {statistics.median(overheads):.2f}; speed-up on 2 threads "
      f"per round {rounds(speedups, 'x')}, median {statistics.median(speedups):.2f}x "
      f"(efficiency {50 * statistics.median(speedups):.0f}%)")
PY
done
