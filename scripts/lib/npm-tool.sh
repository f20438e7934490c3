# shellcheck shell=bash
# Sourced by the install-*.sh scripts: installs one pinned npm package into a folder outside the
# source tree, for tests that run it under node. Does nothing when the package is there; without
# node or npm, or when npm fails, it prints why and returns 0 (the caller's tests then skip or fail,
# as the message says), so bootstrap never stops on it.
#
# npm_tool_install PACKAGE VERSION DIR CONSEQUENCE
#   CONSEQUENCE completes the messages, e.g. "the glTF validation tests will skip".
npm_tool_install() {
    local package=$1 version=$2 dir=$3 consequence=$4
    if [ -f "$dir/node_modules/$package/package.json" ]; then
        echo "$package: present in $dir"
        return 0
    fi
    if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
        echo "$package: node or npm missing, not installed ($consequence)"
        return 0
    fi
    mkdir -p "$dir"
    # --offline first: a machine that installed it once has it in npm's cache.
    if npm install --prefix "$dir" --no-audit --no-fund --offline "$package@$version" >/dev/null 2>&1 ||
        npm install --prefix "$dir" --no-audit --no-fund "$package@$version" >/dev/null; then
        echo "$package: $version installed in $dir"
    else
        echo "$package: npm install failed ($consequence)" >&2
    fi
    return 0
}
