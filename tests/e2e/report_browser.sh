#!/usr/bin/env bash
# report_browser.sh VP OUTDIR ENGINE ARGS...: a short `rtgs-vp run` and its report.html loaded in
# headless Chromium (Debian's chromium, installed by scripts/test.sh): no console message, no
# script error or failed resource (the page counts them in body[data-errors]), every chart drawn
# (data-drawn="1"; on the functional engine the unit charts say "none") and a non-blank screenshot.
set -eu
vp="$1"; out="$2"; engine="$3"; shift 3
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "no chromium on PATH (scripts/test.sh installs Debian's chromium)"; exit 1; }
rm -rf "$out"
"$vp" --quiet run --engine "$engine" --out "$out" "$@" >/dev/null
[ -s "$out/report.html" ] || { echo "report.html missing"; exit 1; }
page="file://$(cd "$out" && pwd)/report.html"
flags=(--headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run --disable-extensions --user-data-dir="$out/.chromium"
       --enable-logging=stderr --v=0)
timeout 180 "$browser" "${flags[@]}" --dump-dom "$page" >"$out/dom.html" 2>"$out/browser-dom.log" \
  || { echo "chromium --dump-dom failed:"; tail -20 "$out/browser-dom.log"; exit 1; }
timeout 180 "$browser" "${flags[@]}" --hide-scrollbars --window-size=1400,3000 --screenshot="$out/screenshot.png" "$page" \
  >/dev/null 2>"$out/browser-shot.log" || { echo "chromium --screenshot failed:"; tail -20 "$out/browser-shot.log"; exit 1; }
if grep -h ':CONSOLE' "$out/browser-dom.log" "$out/browser-shot.log"; then
  echo "the page wrote to the browser console (above)"; exit 1
fi
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3  # Debian's, with python3-pil (matplotlib's dependency)
"$PY" - "$out" "$engine" <<'PY'
import re, sys
out, engine = sys.argv[1], sys.argv[2]
dom = open(out + "/dom.html", encoding="utf-8").read()
body = re.search(r"<body([^>]*)>", dom)
assert body, "no <body> in the dumped DOM"
attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))
assert attrs.get("data-status") == "ready", f"report.js did not finish: body attributes {attrs}"
assert attrs.get("data-errors") == "0", f"the page recorded {attrs.get('data-errors')} error(s)"
charts = dict(re.findall(r'<div class="chart[^"]*" data-chart="([\w-]+)"(?: style="[^"]*")? data-drawn="(\w+)"', dom))
every = re.findall(r'data-chart="([\w-]+)"', dom)
missing = [c for c in every if c not in charts]
assert not missing, f"charts never drawn: {missing}"
unitless = {"time", "energy", "unit-time", "utilisation", "stalls", "traffic", "gantt", "limits-tracking", "limits-keyframes"}
for name, state in charts.items():
    want = "none" if engine == "functional" and name in unitless else "1"
    assert state == want, f"chart {name}: data-drawn={state}, expected {want}"
for needle in ("Summary", "Trajectory from above", "Per-pixel workload", "Effective configuration"):
    assert needle in dom, f"section '{needle}' missing"
assert re.search(r'<img class="map" src="data:image/png;base64,', dom), "no heat map image"
assert re.search(r'<figure><img src="data:image/png;base64,', dom), "no evaluated render"
from PIL import Image, ImageStat
img = Image.open(out + "/screenshot.png").convert("L")
sd = ImageStat.Stat(img).stddev[0]
assert img.size[0] >= 1000 and sd > 10, f"screenshot looks blank: {img.size}, grey-level sd {sd:.1f}"
print(f"ok: report.html ({engine}) loaded in chromium: {len(charts)} charts "
      f"({sum(v == '1' for v in charts.values())} drawn), no console message or error, screenshot sd {sd:.0f}")
PY
