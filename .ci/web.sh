#!/usr/bin/env bash
# Builds the browser bundle into dist/ (index.html, web/ assets, pkg/ with the
# wasm and its JS glue): .ci/web.sh [build|serve [PORT]]
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
cargo build --release --locked --target wasm32-unknown-unknown -p hexfleet-app --bin hexfleet-app
rm -rf dist
mkdir -p dist/pkg
wasm-bindgen --target web --no-typescript --out-dir dist/pkg \
  "$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/hexfleet-app.wasm"
cp index.html dist/
cp web/* dist/
echo "bundle: dist/ (wasm $(stat -c %s dist/pkg/hexfleet-app_bg.wasm) bytes, gzip $(gzip -9c dist/pkg/hexfleet-app_bg.wasm | wc -c) bytes)"
if [ "${1:-build}" = serve ]; then
  port=${2:-8080}
  echo "serving http://127.0.0.1:$port/"
  exec python3 -m http.server "$port" --bind 127.0.0.1 --directory dist
fi
