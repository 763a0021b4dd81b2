#!/usr/bin/env bash
# The README's run command: sets up, builds in release and opens the desktop
# planner on the paper's 300 m x 300 m scenario (or on the plan file given,
# relative to where the command was run).
set -euo pipefail
args=()
for a in "$@"; do
  if [ -e "$a" ]; then args+=("$(realpath "$a")"); else args+=("$a"); fi
done
cd "$(dirname "$0")/.."
bash .ci/setup.sh app
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
exec cargo run --release --locked -p hexfleet-app -- "${args[@]}"
