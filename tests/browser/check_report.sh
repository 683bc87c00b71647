#!/usr/bin/env bash
# The smoke study's report.html in headless Chromium (check_report.mjs): no console error, every video
# plays a frame, every chart label inside its chart; the screenshot stays in the artefact folder. Then
# the same check must fail on a copy with a missing video and a script error, so it cannot pass vacuously.
# Usage: check_report.sh REPORT_DIR   (the smoke test leaves the report there: ctest fixture smoke_report)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
report_dir=$1
[ -f "$report_dir/report.html" ] || { echo "no report at $report_dir (studies.smoke_end_to_end writes it)" >&2; exit 1; }
[ -d "$here/node_modules/playwright-core" ] || {
  echo "playwright-core is not installed: npm ci --prefix $here (./test.sh does it)" >&2; exit 1; }
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || { echo "no Chromium at ${CHROMIUM:-/usr/bin/chromium} (Debian package chromium)" >&2; exit 1; }
node "$here/check_report.mjs" "$report_dir/report.html" "$report_dir/report-screenshot.png"
test -s "$report_dir/report-screenshot.png"

broken=$(mktemp -d /tmp/eb_broken_report_XXXXXX)
trap 'rm -rf "$broken"' EXIT
cp -r "$report_dir/." "$broken/"
videos=("$broken"/videos/*.webm)
[ -f "${videos[0]}" ] || { echo "the smoke report has no videos" >&2; exit 1; }
victim=$(basename "${videos[0]}")
rm "$broken/videos/$victim"
sed -i 's|</body>|<script>console.error("deliberate")</script></body>|' "$broken/report.html"
if node "$here/check_report.mjs" "$broken/report.html" "$broken/shot.png" > "$broken/out.txt" 2>&1; then
  cat "$broken/out.txt"; echo "the check passed a report with a missing video and a console error" >&2; exit 1
fi
grep -q "console error: deliberate" "$broken/out.txt"
grep -q "video .*$victim" "$broken/out.txt"
echo "and it fails on a broken copy (missing $victim, a console error)"
