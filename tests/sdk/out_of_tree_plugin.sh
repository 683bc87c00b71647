#!/usr/bin/env bash
# Builds the example plugin outside this tree against an installed SDK and loads it.
# Usage: out_of_tree_plugin.sh BUILD_DIR EXAMPLE_SOURCE_DIR
set -euo pipefail
build="$1"
example="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/EquivBench/EquivBenchConfig.cmake"
test -f "$work/prefix/include/equivbench/plugin.h"
# the plugin's own project: only find_package(EquivBench) and one equivbench_add_plugin
cp -r "$example" "$work/src"
cmake -S "$work/src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
so="$work/build/policy_knn_bc.so"
test -f "$so"
# the installed command finds it through EQUIVBENCH_PLUGIN_PATH
out="$(EQUIVBENCH_PLUGIN_PATH="$work/build" "$work/prefix/bin/equivbench" plugins)"
echo "$out"
# listed as loaded (indented under its entry), not among the refused
grep -qx "    $so" <<< "$out"
echo "out-of-tree plugin built against $work/prefix and loaded"
