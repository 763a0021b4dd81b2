#!/usr/bin/env bash
# Runs the browser end-to-end test (.ci/e2e/web.test.mjs) against the bundle
# in dist/ (bash .ci/web.sh build) and the desktop app's plan summaries the UI
# tests wrote: .ci/e2e.sh [RUNS] runs the whole file RUNS times in a row
# (default 1), stopping at the first failure, and says how many passed.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1}
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
summaries="$CARGO_TARGET_DIR/tmp"
for name in desktop-summary desktop-area-summary desktop-fleet-summary; do
  [ -s "$summaries/$name.json" ] || { echo "the UI tests wrote no $name.json in $summaries" >&2; exit 1; }
done
[ -d "$summaries/desktop-export-qgc" ] && [ -s "$summaries/desktop-export-qgc.zip" ] \
  || { echo "the UI tests wrote no desktop-export-qgc (folder and .zip) in $summaries" >&2; exit 1; }
[ -s dist/pkg/hexfleet-app_bg.wasm ] || { echo "no browser bundle in dist/ (bash .ci/web.sh build)" >&2; exit 1; }
e2e_out="$CARGO_TARGET_DIR/e2e"
mkdir -p "$e2e_out"
echo "browser screenshots go to $e2e_out"
for run in $(seq "$runs"); do
  started=$(date +%s)
  if ! (cd .ci/e2e && HEXFLEET_DIST="$PWD/../../dist" HEXFLEET_EXPECTED="$summaries/desktop-summary.json" \
    HEXFLEET_EXPECTED_AREA="$summaries/desktop-area-summary.json" \
    HEXFLEET_EXPECTED_FLEET="$summaries/desktop-fleet-summary.json" \
    HEXFLEET_EXPECTED_EXPORT="$summaries/desktop-export-qgc" \
    HEXFLEET_EXAMPLE="$PWD/../../assets/examples/field.geojson" E2E_OUT="$e2e_out" node --test web.test.mjs); then
    echo "e2e run $run of $runs failed ($(( run - 1 )) passed before it)" >&2
    exit 1
  fi
  echo "e2e run $run of $runs passed in $(( $(date +%s) - started )) s"
done
