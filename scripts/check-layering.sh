#!/usr/bin/env bash
# Fails when a module includes what its layer may not use (docs/architecture.md):
# core: OpenMesh and TBB parallel_for only; config: core + JSON; tiler: core + GDAL + GeographicLib
# (+ parallel_for and parallel_pipeline for decoding tiles in parallel and folding them in order).
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
check() {
    local module=$1 pattern=$2 why=$3
    local hits
    hits=$(grep -rnE "#include [<\"]($pattern)" "$module" --include='*.h' --include='*.cpp' || true)
    if [ -n "$hits" ]; then
        echo "layering: $module must not include $why:"
        echo "$hits"
        status=1
    fi
}
check core 'gdal|ogr|cpl_|GeographicLib|spdlog|nlohmann|CLI/|citylod/(config|tiler|scheduler)/|tbb/(flow_graph|parallel_pipeline|task_group|concurrent)' \
    'GDAL, GeographicLib, logging, JSON, the CLI, higher modules or TBB beyond parallel_for'
check config 'gdal|ogr|cpl_|GeographicLib|tbb/|citylod/(tiler|scheduler)/' 'GDAL, TBB or higher modules'
check tiler 'tbb/(flow_graph|task_group|concurrent)|spdlog|citylod/(config|scheduler)/' \
    'TBB beyond parallel_for and parallel_pipeline, logging, config or the scheduler'
check scheduler 'CLI/' 'the CLI'
[ $status -eq 0 ] && echo "layering: ok"
exit $status
