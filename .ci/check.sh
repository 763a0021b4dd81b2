#!/usr/bin/env bash
# Every check CI runs: formatting, lints (native and wasm32), the core's
# dependency rule, and all tests (unit, integration, property, doc, CLI,
# benchmarks run once in test mode, the browser end to end). The README's
# test command.
set -euo pipefail
cd "$(dirname "$0")/.."

bash .ci/setup.sh

# One target dir outside the clone, so repeated runs on one machine reuse builds.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
export CARGO_TERM_COLOR=never
# Mesa wants a private runtime dir; render tests use lavapipe (wgpu picks the CPU adapter).
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

step() { printf '\n=== %s\n' "$*"; }

step "rustfmt"
cargo fmt --all -- --check

step "clippy (native, all targets)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "clippy (the app and hexfleet-core for wasm32, with the browser bans of .ci/wasm-clippy)"
CLIPPY_CONF_DIR=.ci/wasm-clippy cargo clippy -p hexfleet-app -p hexfleet-core --target wasm32-unknown-unknown --locked -- -D warnings

step "hexfleet-core has no GUI or GPU dependency"
if cargo tree -p hexfleet-core -e normal,build --target all --prefix none | grep -Ei '^(egui|eframe|epaint|wgpu|winit|glow|naga|rfd)'; then
  echo "hexfleet-core depends on a GUI or GPU crate" >&2
  exit 1
fi

step "a Vulkan adapter for the render tests (they fail, never skip, without one)"
ls /usr/share/vulkan/icd.d/ 2>/dev/null | grep -q lvp || { echo "lavapipe is not installed" >&2; exit 1; }

step "tests"
# The UI tests write the desktop app's plan summary here for the browser test.
desktop_summary="$CARGO_TARGET_DIR/tmp/desktop-summary.json"
desktop_area_summary="$CARGO_TARGET_DIR/tmp/desktop-area-summary.json"
desktop_fleet_summary="$CARGO_TARGET_DIR/tmp/desktop-fleet-summary.json"
rm -f "$desktop_summary" "$desktop_area_summary"
cargo test --workspace --lib --bins --tests --locked
cargo test --workspace --doc --locked

step "benchmarks, each run once in test mode (cargo bench gives the timings)"
cargo test --workspace --benches --locked

step "browser build, then an end-to-end test in headless Chromium"
bash .ci/web.sh build
e2e_out="$CARGO_TARGET_DIR/e2e"
mkdir -p "$e2e_out"
# What the desktop app (driven by egui_kittest in tests/ui.rs) planned for the
# same default scenario: the browser's summary must equal it.
[ -s "$desktop_summary" ] || { echo "the UI tests wrote no desktop summary ($desktop_summary)" >&2; exit 1; }
[ -s "$desktop_area_summary" ] || { echo "the UI tests wrote no area summary ($desktop_area_summary)" >&2; exit 1; }
echo "browser screenshots go to $e2e_out/web-4-uavs.png and web-5-uavs.png"
(cd .ci/e2e && HEXFLEET_DIST="$PWD/../../dist" HEXFLEET_EXPECTED="$desktop_summary" \
  HEXFLEET_EXPECTED_AREA="$desktop_area_summary" HEXFLEET_EXPECTED_FLEET="$desktop_fleet_summary" HEXFLEET_EXAMPLE="$PWD/../../assets/examples/field.geojson" E2E_OUT="$e2e_out" \
  node --test web.test.mjs)
