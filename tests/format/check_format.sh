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
  # the misformatted fixture exists to fail the check; it is never compiled. Without git (a source
  # tarball) every .cc/.h outside build trees is checked.
  if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    mapfile -t files < <(git ls-files '*.cc' '*.h' ':!tests/format/misformatted.cc')
  else
    mapfile -t files < <(find . \( -name 'build*' -o -name '.git' -o -name results \) -prune -o \
      \( -name '*.cc' -o -name '*.h' \) -type f ! -path './tests/format/misformatted.cc' -print | sed 's|^\./||' | sort)
  fi
  [ "${#files[@]}" -gt 0 ] || { echo "no C++ files found under $src"; exit 1; }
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
