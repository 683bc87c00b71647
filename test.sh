#!/usr/bin/env bash
# Install what is missing, build, and run the test suite (ctest). Arguments pass through to ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$root/scripts/setup.sh" "$root/build" --browser-test
cd "$root/build"
# the soak test (label soak: the smoke study run once, then killed 20 times and resumed; about 11 min) runs only by its
# preset, from the source directory: ctest --preset soak
exec ctest --output-on-failure -j "$(nproc)" -LE soak "$@"
