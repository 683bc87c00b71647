#!/usr/bin/env bash
# The C++ tree is formatted by .clang-format (Google style, 120 columns). Usage:
#   check_format.sh SOURCE_DIR            every tracked .cc/.h file (generated files are not tracked)
#   check_format.sh SOURCE_DIR FILE...    only these files (the test that a misformatted file fails)
# Fix a failure with: clang-format -i FILE (or the list this prints).
set -euo pipefail
src="$1"
shift
cd "$src"
if [ "$#" -gt 0 ]; then
  files=("$@")
else
  # the misformatted fixture exists to fail the check; it is never compiled
  mapfile -t files < <(git ls-files '*.cc' '*.h' ':!tests/format/misformatted.cc')
fi
bad=()
for f in "${files[@]}"; do
  clang-format --style=file:"$src/.clang-format" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if [ "${#bad[@]}" -gt 0 ]; then
  echo "${#bad[@]} of ${#files[@]} files are not formatted by .clang-format; run: clang-format -i ${bad[*]}"
  exit 1
fi
echo "${#files[@]} files formatted"
