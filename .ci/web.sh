#!/usr/bin/env bash
# Builds the browser bundle into dist/ (index.html, web/ assets, pkg/ with the
# wasm and its JS glue): .ci/web.sh [build|serve [PORT]]
# The default profile, web (Cargo.toml), is the bundle to deploy and the one
# CI's end-to-end test drives: size-optimised with link-time optimisation,
# then shrunk by binaryen's wasm-opt (the npm package pinned in
# .ci/e2e/package-lock.json; Debian's is too old for this toolchain's wasm
# features). WEB_PROFILE=release builds the plain release profile and
# WEB_PROFILE=dev the dev profile (debug assertions on), both without
# wasm-opt: the "before" of the size figures, and a quicker build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
profile=${WEB_PROFILE:-web}
case "$profile" in
  web) dir=web ;;
  release) dir=release ;;
  dev) dir=debug ;;
  *) echo "WEB_PROFILE must be web, release or dev, not $profile" >&2; exit 2 ;;
esac
cargo build --profile "$profile" --locked --target wasm32-unknown-unknown -p hexfleet-app --bin hexfleet-app
rm -rf dist
mkdir -p dist/pkg
wasm-bindgen --target web --no-typescript --out-dir dist/pkg \
  "$CARGO_TARGET_DIR/wasm32-unknown-unknown/$dir/hexfleet-app.wasm"
wasm=dist/pkg/hexfleet-app_bg.wasm
sizes() { echo "$(stat -c %s "$1") bytes, gzip -9 $(gzip -9c "$1" | wc -c) bytes"; }
if [ "$profile" = web ]; then
  echo "wasm-bindgen output: $(sizes "$wasm")"
  # -Oz: size first; the features this toolchain's wasm uses by default.
  .ci/e2e/node_modules/.bin/wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
    --strip-debug --strip-producers "$wasm" -o "$wasm.opt"
  mv "$wasm.opt" "$wasm"
fi
cp index.html dist/
cp web/* dist/
echo "bundle ($profile): dist/ (wasm $(sizes "$wasm"))"
if [ "${1:-build}" = serve ]; then
  port=${2:-8080}
  echo "serving http://127.0.0.1:$port/"
  exec python3 -m http.server "$port" --bind 127.0.0.1 --directory dist
fi
