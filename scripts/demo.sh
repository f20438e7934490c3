#!/usr/bin/env bash
# The demo behind `make demo`: simplify the bundled sample block and show what came out.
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
