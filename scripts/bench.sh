#!/usr/bin/env bash
# Runs every benchmark of a build tree; JSON results go to out/bench/ for comparing branches.
set -euo pipefail
build=${1:-build/release}
mkdir -p out/bench
for exe in "$build"/bench/bench_*; do
    [ -x "$exe" ] || continue
    name=$(basename "$exe")
    echo "== $name"
    "$exe" --benchmark_out="out/bench/$name.json" --benchmark_out_format=json
done
