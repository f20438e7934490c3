#!/usr/bin/env bash
# Regenerates data/sample/city/, the bundled sample city: the ten real 3DBAG LoD2.2 buildings of
# ../shared/data/b_lod_models/3dbag/multi_lod.json (CC BY 4.0, 3DBAG by the 3D geoinformation
# group of TU Delft), moved by translations only onto a compact lattice of 2 x 2 tiles of 50 m
# (one building on the tile corner, four on tile borders), on a terrain TIN that meets their walls,
# densified, with normal noise of 20 % of the mean edge. ContextCapture-style export in EPSG:7415
# (RD New + NAP, the 3DBAG's CRS), footprints from the buildings' ground surfaces (GeoJSON and
# GeoPackage in EPSG:28992), truth.json with every building's planes. Deterministic: the same
# command gives the same bytes.
#
# usage: scripts/make-sample-city.sh [CITYLOD_EXE] [CITYJSON]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${1:-build/release/tools/citylod}
source=${2:-../shared/data/b_lod_models/3dbag/multi_lod.json}
out=data/sample/city
if [ ! -x "$exe" ]; then
    echo "make-sample-city: $exe not found; build first (cmake --build build/release --target citylod)" >&2
    exit 1
fi
if [ ! -f "$source" ]; then
    echo "make-sample-city: $source not found" >&2
    exit 1
fi
scratch="$out.partial"
rm -rf "$scratch"
"$exe" -q gen --city "$scratch" --from-cityjson "$source" \
    --tiles 2x2 --tile-size 50 --lot-size 22 --crs EPSG:7415 \
    --edge 0.8 --ground-edge 2.5 --noise 0.2 --seed 1 \
    --decimals 4 --border-jitter 0.0002
rm -rf "$out"
mv "$scratch" "$out"
echo "make-sample-city: wrote $out ($(du -sh "$out" | cut -f1))"
