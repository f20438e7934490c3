#!/usr/bin/env bash
# Installs the Khronos glTF Validator (npm package gltf-validator, Apache-2.0) outside the source
# tree, for the output tests (tests/data/schemas/validate_gltf.cjs). Safe to run any number of
# times; does nothing when the package is already there. Needs Node.js >= 18 and npm; without
# them it prints why and exits 0, and the tests that need the validator skip.
# Folder: $GLTF_VALIDATOR_DIR, else ${XDG_CACHE_HOME:-$HOME/.cache}/citylod/gltf-validator.
set -euo pipefail
# shellcheck source=scripts/lib/npm-tool.sh
. "$(dirname "$0")/lib/npm-tool.sh"

version=2.0.0-dev.3.10
dir=${GLTF_VALIDATOR_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/citylod/gltf-validator}

npm_tool_install gltf-validator "$version" "$dir" "the glTF validation tests will skip"
