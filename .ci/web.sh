#!/usr/bin/env bash
# Builds the browser bundle into dist/ (index.html, web/ assets, pkg/ with the
# wasm and its JS glue): .ci/web.sh [build|serve [PORT]]
# WEB_PROFILE=dev builds with the dev profile (debug assertions on, the
# dependencies optimised); the default, release, is the bundle to deploy and
# the one CI's end-to-end test drives.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
profile=${WEB_PROFILE:-release}
case "$profile" in
  release) dir=release ;;
  dev) dir=debug ;;
  *) echo "WEB_PROFILE must be release or dev, not $profile" >&2; exit 2 ;;
esac
cargo build --profile "$profile" --locked --target wasm32-unknown-unknown -p hexfleet-app --bin hexfleet-app
rm -rf dist
mkdir -p dist/pkg
wasm-bindgen --target web --no-typescript --out-dir dist/pkg \
  "$CARGO_TARGET_DIR/wasm32-unknown-unknown/$dir/hexfleet-app.wasm"
cp index.html dist/
cp web/* dist/
echo "bundle ($profile): dist/ (wasm $(stat -c %s dist/pkg/hexfleet-app_bg.wasm) bytes, gzip $(gzip -9c dist/pkg/hexfleet-app_bg.wasm | wc -c) bytes)"
if [ "${1:-build}" = serve ]; then
  port=${2:-8080}
  echo "serving http://127.0.0.1:$port/"
  exec python3 -m http.server "$port" --bind 127.0.0.1 --directory dist
fi
