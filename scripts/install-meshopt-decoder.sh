#!/usr/bin/env bash
# Installs the reference meshoptimizer decoder (npm package meshoptimizer, MIT; its JavaScript/
# WebAssembly MeshoptDecoder) outside the source tree, for the tests that decode the
# EXT_meshopt_compression GLBs (tests/data/gltf/check_meshopt.cjs). Only the tests use it: the
# product's encoder is our own. Safe to run any number of times; does nothing when the package is
# there. Needs Node.js >= 18 and npm; without them it prints why and exits 0 (the tests then fail).
# Folder: $MESHOPT_DECODER_DIR, else ${XDG_CACHE_HOME:-$HOME/.cache}/citylod/meshoptimizer.
set -euo pipefail
# shellcheck source=scripts/lib/npm-tool.sh
. "$(dirname "$0")/lib/npm-tool.sh"

version=1.3.0
dir=${MESHOPT_DECODER_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/citylod/meshoptimizer}

npm_tool_install meshoptimizer "$version" "$dir" "the meshopt decoding tests will fail"
