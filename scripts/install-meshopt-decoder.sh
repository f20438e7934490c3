#!/usr/bin/env bash
# Installs the reference meshoptimizer decoder (npm package meshoptimizer, MIT; its JavaScript/
# WebAssembly MeshoptDecoder) outside the source tree, for the tests that decode the
# EXT_meshopt_compression GLBs (tests/data/gltf/check_meshopt.cjs). Only the tests use it: the
# product's encoder is our own. Safe to run any number of times; does nothing when the package is
# there. Needs Node.js >= 18 and npm; without them it prints why and exits 0 (the tests then fail).
# Folder: $MESHOPT_DECODER_DIR, else ${XDG_CACHE_HOME:-$HOME/.cache}/citylod/meshoptimizer.
set -euo pipefail

version=1.3.0
dir=${MESHOPT_DECODER_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/citylod/meshoptimizer}

if [ -f "$dir/node_modules/meshoptimizer/package.json" ]; then
    echo "meshoptimizer: present in $dir"
    exit 0
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "meshoptimizer: node or npm missing, not installed (the meshopt decoding tests will fail)"
    exit 0
fi
mkdir -p "$dir"
# --offline first: a machine that installed it once has it in npm's cache.
if npm install --prefix "$dir" --no-audit --no-fund --offline "meshoptimizer@$version" >/dev/null 2>&1 ||
    npm install --prefix "$dir" --no-audit --no-fund "meshoptimizer@$version" >/dev/null; then
    echo "meshoptimizer: $version installed in $dir"
else
    echo "meshoptimizer: npm install failed (the meshopt decoding tests will fail)" >&2
    exit 0
fi
