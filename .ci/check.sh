#!/usr/bin/env bash
# Every check CI runs: formatting, lints (native and wasm32), the core's
# dependency rule, and all tests (unit, integration, property, doc, CLI,
# benchmarks in test mode). The README's test command.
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

step "clippy (hexfleet-core for wasm32)"
cargo clippy -p hexfleet-core --target wasm32-unknown-unknown --locked -- -D warnings

step "hexfleet-core has no GUI or GPU dependency"
if cargo tree -p hexfleet-core -e normal,build --target all --prefix none | grep -Ei '^(egui|eframe|epaint|wgpu|winit|glow|naga|rfd)'; then
  echo "hexfleet-core depends on a GUI or GPU crate" >&2
  exit 1
fi

step "a Vulkan adapter for the render tests (they fail, never skip, without one)"
ls /usr/share/vulkan/icd.d/ 2>/dev/null | grep -q lvp || { echo "lavapipe is not installed" >&2; exit 1; }

step "tests"
cargo test --workspace --lib --bins --tests --locked
cargo test --workspace --doc --locked

step "benchmarks compile (they run with cargo bench, not in CI)"
cargo test --workspace --benches --no-run --locked
