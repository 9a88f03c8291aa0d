#!/bin/bash
# Region planes of a walk's saved maps against their ground truth.
#
# usage: scripts/region-plane-errors.sh MAPS_DIR [EVERY] [-- segment options...]
#   MAPS_DIR  a folder written by `footfall walk --save-maps MAPS_DIR`
#   EVERY     use every EVERY-th replanning (default 1)
#   after --  passed to `footfall segment`, e.g. --set terrain.noisy_normal_difference_cap_deg=4
# Re-segments each replanning's map window, judges the regions with `footfall eval regions
# --truth`, and prints the foot-centre area of all regions and of those whose plane is 2-80 deg
# off the true face under them (over 80: foot centres past the raster's edge).
# FOOTFALL selects the binary (default build/release/bin/footfall).
set -euo pipefail
dir=${1:?usage: region-plane-errors.sh MAPS_DIR [EVERY] [-- segment options...]}
shift
every=1
if [[ $# -gt 0 && $1 != "--" ]]; then every=$1; shift; fi
[[ $# -gt 0 && $1 == "--" ]] && shift
bin=${FOOTFALL:-build/release/bin/footfall}
[[ -x $bin ]] || { echo "region-plane-errors: no footfall binary at '$bin' (set FOOTFALL)" >&2; exit 2; }
[[ -d $dir ]] || { echo "region-plane-errors: no maps folder '$dir'" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
k=0
shopt -s nullglob
for truth in "$dir"/replan_*.truth.heightmap.yaml; do
  k=$((k + 1))
  (( (k - 1) % every == 0 )) || continue
  map=${truth%.truth.heightmap.yaml}.heightmap.yaml
  "$bin" -q segment "$map" --out "$tmp/regions.json" "$@" > /dev/null
  "$bin" -q eval regions "$tmp/regions.json" --truth "$truth" --json "$tmp/eval_$k.json" > /dev/null
done
(( k > 0 )) || { echo "region-plane-errors: no replan_NNNN.truth.heightmap.yaml in '$dir'" >&2; exit 2; }
python3 - "$tmp" <<'PY'
import glob, json, sys
total = bad = 0.0
files = sorted(glob.glob(sys.argv[1] + "/eval_*.json"))
for f in files:
    for r in json.load(open(f))["per_region"]:
        total += r["foot_centre_area_m2"]
        if 2.0 < r["normal_error_deg"] < 80.0:
            bad += r["foot_centre_area_m2"]
print(f"{len(files)} replannings: foot-centre area {total:.2f} m^2, on planes 2-80 deg off {bad:.2f} m^2 "
      f"({100.0 * bad / max(total, 1e-12):.1f}%)")
PY
