#!/usr/bin/env bash
# Runs the longest end-to-end path footfall has on its built-in defaults and writes the outputs
# to the given folder. Usage: scripts/demo.sh FOOTFALL_BINARY OUT_DIR
set -euo pipefail
footfall=${1:?footfall binary}
out=${2:?output folder}
mkdir -p "$out"

"$footfall" config print > "$out/config.yaml"

echo
echo "footfall demo outputs:"
echo "  effective configuration: $out/config.yaml"
