#!/usr/bin/env bash
# sweep_html.sh VP OUTDIR: a 4-point sweep's sweep.html in headless Chromium: the script ran
# without a console message, the chart is drawn with its Pareto front, every finished point links
# to its report.html (which exists), and the table shows the main figures in human units.
set -eu
vp="$1"; out="$2"
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "FAIL: no chromium on PATH (scripts/test.sh installs Debian's chromium)"; exit 1; }
rm -rf "$out"; mkdir -p "$out"
cat >"$out/grid.yaml" <<'YAML'
run: [--frames, 2, --size, 32x24, --set, slam.init_iters=10, --set, slam.tracking_iters=5, --set, slam.mapping_iters=3]
set:
  tech.gmu: [true, false]
  re.count: [8, 16]
YAML
"$vp" sweep --grid "$out/grid.yaml" --out "$out/s" --jobs 2 > "$out/sweep.log" 2>&1 || { cat "$out/sweep.log"; exit 1; }
flags=(--headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run --disable-extensions
       --user-data-dir="$out/.chromium" --enable-logging=stderr --v=0)
timeout 180 "$browser" "${flags[@]}" --dump-dom "file://$out/s/sweep.html" > "$out/dom.html" 2> "$out/browser.log" ||
  { echo "FAIL: chromium"; tail -20 "$out/browser.log"; exit 1; }
if grep -h ':CONSOLE' "$out/browser.log"; then echo "FAIL: the page wrote to the browser console (above)"; exit 1; fi
python3 - "$out" <<'PY'
import os, re, sys
out = sys.argv[1]
dom = open(out + "/dom.html", encoding="utf-8").read()
body = dict(re.findall(r'([\w-]+)="([^"]*)"', re.search(r"<body([^>]*)>", dom).group(1)))
assert body.get("data-status") == "ready", body
assert body.get("data-links") == "4", body
chart = dict(re.findall(r'(data-[\w-]+)="([^"]*)"', re.search(r'<div class="chart"([^>]*)>', dom).group(1)))
assert chart.get("data-drawn") == "1" and int(chart.get("data-front", "0")) >= 1, chart
hrefs = re.findall(r'<a href="(points/[0-9a-f]{16}/run/report.html)"', dom)
assert len(hrefs) == 4 and all(os.path.exists(os.path.join(out, "s", h)) for h in hrefs), hrefs
for h in ("energy / frame (mJ)", "FPS tracking", "ATE (cm)", "tech.gmu", "re.count"):
    assert f"<th>{h}</th>" in dom, h
print(f"ok: sweep.html drawn, Pareto front of {chart['data-front']} points, 4 links to existing reports")
PY
