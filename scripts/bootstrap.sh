#!/usr/bin/env bash
# Installs the Debian packages citylod needs, and only those that are missing; apt is not touched
# when everything is present. Safe to run any number of times.
set -euo pipefail

# libjs-three: the run report's 3D view (vendored into each report); chromium: `citylod render` and
# the report's browser test.
packages=(
    build-essential cmake ninja-build pkg-config git clang-format
    libopenmesh-dev libtbb-dev libgdal-dev gdal-bin libgeographiclib-dev libspdlog-dev nlohmann-json3-dev
    libgtest-dev libgmock-dev libcli11-dev libbenchmark-dev libtinygltf-dev python3-jsonschema libssl-dev
    libjs-three chromium
)

# Optional targets add theirs (the peer benchmark: CGAL, meshoptimizer).
read -r -a extra <<< "${EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")

missing=()
for pkg in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "bootstrap: all ${#packages[@]} packages present"
    "$(dirname "$0")/install-gltf-validator.sh"
    "$(dirname "$0")/install-meshopt-decoder.sh"
    exit 0
fi

echo "bootstrap: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
    sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
"$(dirname "$0")/install-gltf-validator.sh"
"$(dirname "$0")/install-meshopt-decoder.sh"
