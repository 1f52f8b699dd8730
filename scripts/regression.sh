#!/usr/bin/env bash
# Regression check for refactors: the main job and a 90-pair sweep on study robots must give
# the same job keys and the same table bytes as the recorded fingerprint.
#
#   scripts/regression.sh                 # run into a fresh store, compare with the recorded baseline
#   scripts/regression.sh --record        # (re)record the baseline from this checkout
#
# Needs the study's data at ../shared (as the README's set-up). About 4-5 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
CORO=${CORO:-.venv/bin/coro}
PY=${PY:-.venv/bin/python}
BASELINE=scripts/regression/baseline.json
WORK=$(mktemp -d /tmp/coro-regression.XXXXXX)
STORE=$WORK/store
ROBOTS=quad_00,quad_01,quad_02,quad_03,quad_04,hex_00,hex_01,hex_02,hex_03,hex_05
"$CORO" run configs/quick.toml --store "$STORE" --out "$WORK/report" > "$WORK/run.log"
"$CORO" pairs configs/quick.toml --store "$STORE" --robots "$ROBOTS" --gamma 10 > "$WORK/pairs.log"
"$PY" scripts/fingerprint.py record "$STORE" "$WORK/fingerprint.json"
if [[ "${1:-}" == "--record" ]]; then
  cp "$WORK/fingerprint.json" "$BASELINE"
  echo "recorded $BASELINE"
else
  "$PY" scripts/fingerprint.py compare "$BASELINE" "$WORK/fingerprint.json"
fi
