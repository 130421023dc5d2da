#!/usr/bin/env bash
# The report in a real browser: fits the shipped Pose2Sim trial, writes its report with the video,
# loads it in Debian's headless Chromium, and checks the screenshot (not blank), the page (plots,
# contact sheet, a decoded video) and the console (no message at all). A page with a console error
# and no plots is checked first and must fail, so that the checks are known to catch what they
# look for. Usage: browser_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v chromium >/dev/null || { echo "browser test: chromium is not installed (tools/test.sh installs it)"; exit 1; }

browse() {  # browse PAGE OUT_PREFIX: screenshot, DOM after scripts ran, and the browser's log
  local flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
               --disable-component-update --disable-sync --hide-scrollbars --virtual-time-budget=5000)
  timeout 120 chromium "${flags[@]}" --user-data-dir="$work/profile-$2" --window-size=1280,2600 \
    --screenshot="$work/$2.png" "file://$1" >/dev/null 2>&1
  timeout 120 chromium "${flags[@]}" --user-data-dir="$work/profile-$2-dom" --enable-logging=stderr --v=0 \
    --dump-dom "file://$1" >"$work/$2.dom" 2>"$work/$2.log"
}

check() {  # check PAGE NAME: prints what it found, returns 1 when a check fails
  local page=$1 name=$2 status=0
  browse "$page" "$name"
  [ -s "$work/$name.png" ] || { echo "$name: no screenshot"; return 1; }
  # The screenshot, 128 pixels wide in grey: share of pixels that are not near-white, and the spread.
  local stats
  stats=$(ffmpeg -loglevel error -i "$work/$name.png" -vf scale=128:-1 -f rawvideo -pix_fmt gray - |
          python3 -c 'import sys, statistics; d = sys.stdin.buffer.read(); print(len(d), sum(v < 235 for v in d) / len(d), statistics.pstdev(d))')
  read -r pixels inked spread <<<"$stats"
  local svgs imgs video console
  svgs=$(grep -o '<svg' "$work/$name.dom" | wc -l || true)
  imgs=$(grep -o 'src="data:image/png;base64,' "$work/$name.dom" | wc -l || true)
  video=$(grep -o 'data-state="[a-z]*"' "$work/$name.dom" | head -1 || true)
  console=$(grep -c 'CONSOLE' "$work/$name.log" || true)
  echo "$name: screenshot $pixels grey pixels, $(printf '%.3f' "$inked") not white, spread $(printf '%.1f' "$spread"); $svgs svg plots, $imgs images, video ${video:-none}, $console console message(s)"
  python3 -c "import sys; sys.exit(0 if float('$inked') > 0.05 and float('$spread') > 10 else 1)" ||
    { echo "$name: FAIL the screenshot is blank"; status=1; }
  [ "$svgs" -ge 10 ] || { echo "$name: FAIL fewer than 10 plots"; status=1; }
  [ "$imgs" -ge 1 ] || { echo "$name: FAIL no contact sheet"; status=1; }
  [ "$video" = 'data-state="loaded"' ] || { echo "$name: FAIL the video did not decode"; status=1; }
  [ "$console" -eq 0 ] || { grep 'CONSOLE' "$work/$name.log" | head -3; echo "$name: FAIL console messages"; status=1; }
  return $status
}

cat >"$work/bad.html" <<'HTML'
<!DOCTYPE html><html><body><p>no plots</p><script>console.error("deliberate error");</script></body></html>
HTML
if check "$work/bad.html" control; then echo "browser test: the control page passed; the checks catch nothing"; exit 1; fi
echo "browser test: the control page fails as it should"

trc="$root/examples/pose2sim_demo_participant1_static_12f_body25b.trc"
"$build/kinefit" fit "$trc" --layout body25b --up y --ground 0 --model "$root/mjcf/scene.xml" --out "$work/fit" --quiet >/dev/null
"$build/kinefit" report "$work/fit" --video --quiet
check "$work/fit/report.html" report
if [ -n "${KINEFIT_SCREENSHOT_DIR:-}" ]; then cp "$work/report.png" "$KINEFIT_SCREENSHOT_DIR/report.png"; fi
echo "browser test: report.html passes in $(chromium --version 2>/dev/null)"
