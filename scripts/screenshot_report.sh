#!/usr/bin/env bash
# A headless-browser screenshot of a report, to look at it as a reader does (issue 15).
# Usage: scripts/screenshot_report.sh reports/<profile>/index.html out.png [WIDTHxHEIGHT]
# Needs Chromium (Debian: apt-get install chromium).
set -euo pipefail
page=$(realpath "${1:?usage: scripts/screenshot_report.sh REPORT.html OUT.png [WIDTHxHEIGHT]}")
out=$(realpath -m "${2:?usage: scripts/screenshot_report.sh REPORT.html OUT.png [WIDTHxHEIGHT]}")
size=${3:-1280x3000}
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
[ -n "$browser" ] || { echo "screenshot_report: no Chromium found (apt-get install chromium)" >&2; exit 1; }
"$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size="${size/x/,}" \
    --screenshot="$out" "file://$page" >/dev/null 2>&1
[ -s "$out" ] || { echo "screenshot_report: $browser wrote no screenshot" >&2; exit 1; }
echo "$out"
