#!/usr/bin/env bash
# Shared set-up of run.sh and test.sh: install missing Debian packages, configure, build.
# Usage: scripts/setup.sh [build-dir] [--browser-test]
#   --browser-test: also install the browser test's npm package (test.sh; run.sh does not need it)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
browser_test="${2:-}"

mapfile -t wanted < <(grep -v '^\s*#' "$root/scripts/packages.txt" | sed 's/\s*$//' | grep -v '^$')
missing=()
for pkg in "${wanted[@]}"; do
  # dpkg-query is fast; skip apt entirely when everything is present
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
if ((${#missing[@]})); then
  echo "[setup] installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo=""
  [[ $(id -u) -ne 0 ]] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs="$(nproc)"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$jobs"

# playwright-core, pinned by tests/browser/package-lock.json; it drives Debian's Chromium, never a
# browser of its own
if [[ "$browser_test" == "--browser-test" && ! -d "$root/tests/browser/node_modules/playwright-core" ]]; then
  echo "[setup] installing the browser test's npm package (playwright-core)"
  npm ci --prefix "$root/tests/browser" --no-audit --no-fund --loglevel=error
fi
