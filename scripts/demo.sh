#!/usr/bin/env bash
# The demo behind `make demo`: simplify the bundled sample block, then run the city pipeline on the
# bundled sample city (or, while there is none, on the block cut into buildings by components).
set -euo pipefail
citylod=$1
out=$2
sample=data/sample/b9_block.off
mkdir -p "$out"
"$citylod" --version
"$citylod" info "$sample"
"$citylod" simplify "$sample" "$out/b9_block.ply" --lods 0.25,0.05 --report "$out/report.json"
"$citylod" simplify "$sample" "$out/b9_block_auto.obj"
echo
echo "demo: outputs in $out/:"
ls -l "$out"

echo
city_out="$out/city"
if [ -f data/sample/city/footprints.gpkg ]; then
    "$citylod" run --input data/sample/city --footprints data/sample/city/footprints.gpkg \
        --out "$city_out" --progress log --formats obj,glb,cityjson,cityjsonseq,3dtiles
elif [ -d data/sample/city ]; then
    "$citylod" run --input data/sample/city --out "$city_out" --progress log
else
    "$citylod" run --input "$sample" --split components --allow-local --lods 0.25,auto \
        --out "$city_out" --progress log
fi
echo
echo "demo: city run manifest: $city_out/manifest.json"
echo "demo: building LODs in $city_out/buildings/<id>/lod<k>.obj, reassembled tiles in $city_out/tiles/"
echo "demo: report (open in a browser): $city_out/report.html"
[ -f "$city_out/city.city.json" ] && echo "demo: CityJSON $city_out/city.city.json, 3D Tiles $city_out/tiles/tileset.json"
true
