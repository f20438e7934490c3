#!/usr/bin/env bash
# `make bench-peers`: builds the peer comparison (CGAL, meshoptimizer from Debian), runs it on the
# synthetic buildings, the paper's torus and the real meshes, and regenerates the peer sections
# of docs/benchmarks.md, docs/benchmarks-peers.md and the plots in docs/img/.
set -euo pipefail
cd "$(dirname "$0")/.."
EXTRA_PACKAGES="libcgal-dev libeigen3-dev libmeshoptimizer-dev" scripts/bootstrap.sh
cmake --preset peers ${CMAKE_FLAGS:-}
cmake --build --preset peers -j "$(nproc)"
mkdir -p out/peers
results=out/peers/results.jsonl
real_dir=../shared/data/a_real_meshes
build/peers/bench/peers/citylod_peers "$results" --real "$real_dir" ${PEERS_ARGS:-}
machine="Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo), \
$(. /etc/os-release && echo "$PRETTY_NAME"), $(c++ --version | head -1); one thread per method, \
$(date -u +%Y-%m-%d)."
python3 scripts/render-peers.py "$results" docs "$machine"
echo "bench-peers: results in $results; docs/benchmarks.md and docs/benchmarks-peers.md regenerated"
