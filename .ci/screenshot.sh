#!/usr/bin/env bash
# Runs the desktop app under Xvfb (software rendering, lavapipe) and saves a
# screenshot of the screen: .ci/screenshot.sh OUT.png [SECONDS] [APP ARGS...]
# (HOVER=1 leaves the pointer at the screen's centre, over the map;
# POINTER="X Y" moves it there, e.g. over a timeline bar for its tooltip).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: .ci/screenshot.sh OUT.png [SECONDS] [APP ARGS...]}
wait_s=${2:-6}
shift $(( $# >= 2 ? 2 : 1 ))
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/hexfleet-target}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
profile=${PROFILE:-debug}
bin="$CARGO_TARGET_DIR/$profile/hexfleet-app"
[ -x "$bin" ] || { echo "build the app first ($bin)" >&2; exit 1; }
# A throw-away home, so the screenshot shows the default scenario, not a stored one.
home=$(mktemp -d)
HOME="$home" xvfb-run -a -s '-screen 0 1280x800x24' bash -c '
  "$0" "$@" & app=$!
  sleep '"$wait_s"'
  if [ -n "${POINTER:-}" ]; then
    xdotool mousemove $POINTER; sleep 0.3; xdotool mousemove_relative 1 0
    sleep 1.5
  elif [ -z "${HOVER:-}" ]; then
    xdotool mousemove 1279 799
  fi
  sleep 0.5
  import -window root '"$out"'
  kill $app
' "$bin" "$@"
echo "screenshot: $out"
