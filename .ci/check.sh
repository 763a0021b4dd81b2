#!/usr/bin/env bash
# Every check CI runs: formatting, lints (native and wasm32), the core's
# dependency rule, and all tests (unit, integration, property, doc, CLI,
# benchmarks run once in test mode, the browser end to end). The README's
# test command.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step's wall time, printed at the end (also when a step fails): where
# a cold run's time goes.
step_times=()
step_name=""
step_started=$(date +%s)
run_started=$step_started
end_step() {
  local now
  now=$(date +%s)
  [ -n "$step_name" ] && step_times+=("$(printf '%6d s  %s' $((now - step_started)) "$step_name")")
  step_started=$now
}
step() { end_step; step_name="$*"; printf '\n=== %s\n' "$*"; }
report_times() {
  local status=$?
  end_step
  step_name=""
  printf '\n=== time per step\n'
  printf '%s\n' "${step_times[@]}"
  printf '%6d s  in all (exit %d)\n' $(( $(date +%s) - run_started )) "$status"
}
trap report_times EXIT

step "set-up (Debian packages, Rust components and targets, wasm-bindgen-cli, Node packages)"
bash .ci/setup.sh

# One target dir outside the clone, so repeated runs on one machine reuse builds.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
export CARGO_TERM_COLOR=never
# Mesa wants a private runtime dir; render tests use lavapipe (wgpu picks the CPU adapter).
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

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

step "build the tests"
cargo test --workspace --lib --bins --tests --benches --locked --no-run

step "tests (unit, integration, property, CLI, render snapshots, UI)"
# The UI tests write the desktop app's plan summary here for the browser test.
desktop_summary="$CARGO_TARGET_DIR/tmp/desktop-summary.json"
desktop_area_summary="$CARGO_TARGET_DIR/tmp/desktop-area-summary.json"
desktop_fleet_summary="$CARGO_TARGET_DIR/tmp/desktop-fleet-summary.json"
rm -f "$desktop_summary" "$desktop_area_summary" "$desktop_fleet_summary"
rm -rf "$CARGO_TARGET_DIR/tmp/desktop-export-qgc" "$CARGO_TARGET_DIR/tmp/desktop-export-qgc.zip"
cargo test --workspace --lib --bins --tests --locked

step "doc tests"
cargo test --workspace --doc --locked

step "benchmarks, each run once in test mode (cargo bench gives the timings)"
cargo test --workspace --benches --locked

# The bundle to deploy (the web profile, then wasm-opt): the one the
# end-to-end test drives. (A dev-profile bundle planned 2.4 times slower.)
step "browser build (web profile and wasm-opt)"
bash .ci/web.sh build

step "browser end-to-end test in headless Chromium"
bash .ci/e2e.sh
