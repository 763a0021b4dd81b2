#!/usr/bin/env bash
# The README's run command: sets up, builds in release and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
exec cargo run --release --locked -p hexfleet-cli -- paper "$@"
