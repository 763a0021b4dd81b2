#!/usr/bin/env bash
# Installs everything the checks and the app need on a fresh machine.
# Idempotent: each step is skipped when its tool is already there.
set -euo pipefail

have_component() { rustup component list --installed 2>/dev/null | grep -q "^$1"; }
for component in clippy rustfmt; do
  have_component "$component" || rustup component add "$component"
done
rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
