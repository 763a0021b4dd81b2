#!/usr/bin/env bash
# Installs everything the checks and the app need on a fresh machine
# (Debian 12, as root or with sudo). Idempotent and quick when all is there.
# `setup.sh app` installs only what the desktop app needs.
set -euo pipefail
mode=${1:-all}

# Rust components and targets (the toolchain's own installer).
have_component() { rustup component list --installed 2>/dev/null | grep -q "^$1"; }
for component in clippy rustfmt; do
  have_component "$component" || rustup component add "$component"
done
rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown

# Debian packages: lavapipe (CPU Vulkan) and Mesa's EGL/GL for GPU-less
# rendering; Xvfb, xauth, xdotool and ImageMagick to run and look at the app;
# Chromium for the browser build's end-to-end test.
packages=(mesa-vulkan-drivers libvulkan1 libegl-mesa0 libgl1-mesa-dri xvfb xauth xdotool imagemagick chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "$mode" = app ] && exit 0

# The browser build: wasm-bindgen-cli at exactly the version of the
# wasm-bindgen crate in Cargo.lock (they must match).
cd "$(dirname "$0")/.."
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)
if ! wasm-bindgen --version 2>/dev/null | grep -qx "wasm-bindgen $want"; then
  cargo install wasm-bindgen-cli --version "$want"
fi

# The end-to-end test's Node packages (pinned in .ci/e2e/package-lock.json).
if [ ! -d .ci/e2e/node_modules/playwright-core ] || [ ! -d .ci/e2e/node_modules/pngjs ]; then
  (cd .ci/e2e && npm ci --no-audit --no-fund --silent)
fi
