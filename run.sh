#!/usr/bin/env bash
# Install what is missing, build, and run the main job: the quick study of the whole comparison
# matrix. Arguments pass through to `equivbench run` (another study file, -j N, --backend B, ...).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$root/scripts/setup.sh" "$root/build"
args=("$@")
if ((${#args[@]} == 0)) || [[ "${args[0]}" == -* ]]; then
  args=("$root/studies/quick.yaml" "${args[@]}")
fi
exec "$root/build/bin/equivbench" run "${args[@]}"
