#!/usr/bin/env bash
# Installs what the checks (`setup.sh`, the default) or only the desktop app
# (`setup.sh app`) need on a fresh machine (Debian 12, as root or with sudo).
# Idempotent and quick when all is there.
set -euo pipefail
mode=${1:-all}
cd "$(dirname "$0")/.."

# Debian packages. The app: lavapipe (CPU Vulkan) and Mesa's EGL/GL, so that
# it renders on a machine without a GPU, and the X11 keyboard library winit
# loads. The checks add Xvfb, xauth, xdotool and ImageMagick (run and look at
# the app) and Chromium (the browser build's end-to-end test).
app_packages=(mesa-vulkan-drivers libvulkan1 libegl-mesa0 libgl1-mesa-dri libxkbcommon-x11-0)
check_packages=(xvfb xauth xdotool imagemagick chromium)
packages=("${app_packages[@]}")
[ "$mode" = app ] || packages+=("${check_packages[@]}")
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

# Rust components and targets for the checks (the toolchain's own installer).
have_component() { rustup component list --installed 2>/dev/null | grep -q "^$1"; }
for component in clippy rustfmt; do
  have_component "$component" || rustup component add "$component"
done
rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown

# The browser build: wasm-bindgen-cli at exactly the version of the
# wasm-bindgen crate in Cargo.lock (they must match). Without its default
# TLS (the test runner's downloads, which the bundle never uses) it builds
# without aws-lc's C sources.
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)
if ! wasm-bindgen --version 2>/dev/null | grep -qx "wasm-bindgen $want"; then
  cargo install wasm-bindgen-cli --version "$want" --no-default-features
fi

# The browser build's wasm optimiser and the end-to-end test's Node packages
# (pinned in .ci/e2e/package-lock.json).
if [ ! -d .ci/e2e/node_modules/playwright-core ] || [ ! -d .ci/e2e/node_modules/pngjs ] \
  || [ ! -x .ci/e2e/node_modules/.bin/wasm-opt ]; then
  (cd .ci/e2e && npm ci --no-audit --no-fund --silent)
fi
