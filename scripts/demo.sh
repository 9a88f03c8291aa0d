#!/usr/bin/env bash
# What `make demo` runs: the main job (`footfall walk` on its built-in defaults: the uneven-gaps
# course with stereo perception), then a walk over the stairs course with ground-truth
# perception, which shows the whole loop end to end. Usage: scripts/demo.sh FOOTFALL_BINARY OUT_DIR
set -euo pipefail
footfall=${1:?footfall binary}
out=${2:?output folder}
mkdir -p "$out"

"$footfall" config print > "$out/config.yaml"
echo "== footfall walk (defaults: uneven-gaps, stereo perception)"
"$footfall" walk --out "$out/walk"
echo
echo "== footfall walk --course stairs --perception gt"
"$footfall" walk --course stairs --perception gt --out "$out/walk-stairs-gt"

# The main job's report as a person opens it: its size and the time until the 3D view is drawn
# in headless Chromium (skipped when Chromium is absent).
probe="$(dirname "$footfall")/report_probe"
if [[ -x "$probe" ]] && { command -v chromium >/dev/null || command -v chromium-browser >/dev/null; }; then
  echo
  echo "== report_probe $out/walk/report.html"
  "$probe" "$out/walk/report.html" --json "$out/walk/report_probe.json" --force || echo "(the report did not open cleanly)"
fi

echo
echo "footfall demo outputs:"
echo "  effective configuration: $out/config.yaml"
echo "  main job:                $out/walk/report.html  (metrics.json, figures/, plans.jsonl, ...)"
echo "  stairs, ground truth:    $out/walk-stairs-gt/report.html"
