#!/usr/bin/env bash
# Builds the example plugin outside this tree against an installed SDK and loads it; then builds a
# plugin of ABI version 1 (as the loader sees one: its C-layout header says version 1) and checks that
# it is refused with both version numbers named.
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

# a plugin built against SDK 0.1.0 (ABI 1): only its descriptor's first two fields matter to the loader
abi="$(sed -n 's/^#define EQUIVBENCH_ABI_VERSION \([0-9]*\)$/\1/p' "$work/prefix/include/equivbench/plugin.h")"
test "$abi" -ge 2
mkdir -p "$work/old"
cat > "$work/old/abi1.c" <<'EOF_C'
#include <stdint.h>
struct header { uint32_t abi_version, struct_size; };
static const struct header descriptor = {1, 344};
__attribute__((visibility("default"))) const struct header* equivbench_plugin_entry(void) { return &descriptor; }
EOF_C
cc -shared -fPIC -o "$work/old/policy_abi1.so" "$work/old/abi1.c"
out="$(EQUIVBENCH_PLUGIN_PATH="$work/old" "$work/prefix/bin/equivbench" plugins)"
echo "$out"
grep -q "policy_abi1.so: built for plugin ABI version 1, but this equivbench uses ABI version $abi" <<< "$out"
echo "a version-1 plugin is refused with both numbers named"
