#!/usr/bin/env bash
# Installs the Khronos glTF Validator (npm package gltf-validator, Apache-2.0) outside the source
# tree, for the output tests (tests/data/schemas/validate_gltf.cjs). Safe to run any number of
# times; does nothing when the package is already there. Needs Node.js >= 18 and npm; without
# them it prints why and exits 0, and the tests that need the validator skip.
# Folder: $GLTF_VALIDATOR_DIR, else ${XDG_CACHE_HOME:-$HOME/.cache}/citylod/gltf-validator.
set -euo pipefail

version=2.0.0-dev.3.10
dir=${GLTF_VALIDATOR_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/citylod/gltf-validator}

if [ -f "$dir/node_modules/gltf-validator/package.json" ]; then
    echo "gltf-validator: present in $dir"
    exit 0
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "gltf-validator: node or npm missing, not installed (the glTF validation tests will skip)"
    exit 0
fi
mkdir -p "$dir"
# --offline first: a machine that installed it once has it in npm's cache.
if npm install --prefix "$dir" --no-audit --no-fund --offline "gltf-validator@$version" >/dev/null 2>&1 ||
    npm install --prefix "$dir" --no-audit --no-fund "gltf-validator@$version" >/dev/null; then
    echo "gltf-validator: $version installed in $dir"
else
    echo "gltf-validator: npm install failed (the glTF validation tests will skip)" >&2
    exit 0
fi
