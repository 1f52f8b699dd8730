#!/usr/bin/env bash
# Regression check for refactors: every job kind the project makes must give the same job keys
# and the same table bytes as the recorded fingerprint, and every command the same output.
#
#   scripts/regression.sh                 # run into a fresh store, compare with the recorded baseline
#   scripts/regression.sh --record        # (re)record the baseline from this checkout
#
# What runs, into one fresh store: the main job (coro run configs/quick.toml), a 90-pair sweep
# on ten of the study's robots, and on a small config (the study's calibrated bodies, a 20 s
# protocol at Γ = 10, seven robots): chains, a society, a sound heard, a sound teacher for one
# learner and for a sweep, chains seeded by a sound, a sonified pair, one `coro learn` pair and a
# two-generation calibration of each body. Needs the study's data at ../shared (as the README's
# set-up). About 9 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
CORO=${CORO:-.venv/bin/coro}
PY=${PY:-.venv/bin/python}
BASELINE=scripts/regression/baseline.json
OUTPUTS=scripts/regression/outputs.txt
WORK=$(mktemp -d /tmp/coro-regression.XXXXXX)
STORE=$WORK/store
LEGACY=$(cd ../shared/legacy && pwd -P)
ROBOTS=quad_00,quad_01,quad_02,quad_03,quad_04,hex_00,hex_01,hex_02,hex_03,hex_05
SMALL=quad_01,quad_05,quad_09,hex_03,hex_06,hex_10,hex_14

cat > "$WORK/small.toml" <<EOF
extends = "$PWD/configs/study.toml"
name = "regression-small"
[robots]
source = "legacy"
legacy_path = "$LEGACY"
[protocol]
seconds = 20.0
gammas = [10.0]
[chain]
chains = 4
length = 3
seed = 2
[society]
size = 0
rounds = 2
topology = "random"
degree = 2
[calibration]
population = 4
generations = 2
seconds = 10.0
evaluations = 1
[runner]
backend = "loky"
workers = 2
EOF

# Each command's output, with the run's folder and wall times taken out, is compared too.
log() { # NAME ARGS...: run coro, keep its stdout under NAME
  local name=$1
  shift
  { echo "== $name"; "$CORO" "$@" | sed -e "s#$WORK#WORK#g" -e 's/[0-9.]\+ \?s\b/Ts/g'; } >> "$WORK/outputs.txt"
}
log run run configs/quick.toml --store "$STORE" --out "$WORK/report"
log pairs pairs configs/quick.toml --store "$STORE" --robots "$ROBOTS" --gamma 10
log chain chain "$WORK/small.toml" --store "$STORE" --robots "$SMALL"
log society society "$WORK/small.toml" --store "$STORE" --robots "$SMALL"
log listen listen examples/loop-100bpm.wav --config "$WORK/small.toml" --store "$STORE"
log learn-wav learn --config "$WORK/small.toml" --store "$STORE" --teacher-wav examples/loop-100bpm.wav quad_01
log pairs-wav pairs "$WORK/small.toml" --store "$STORE" --robots "$SMALL" --teachers-wav examples
log chain-wav chain "$WORK/small.toml" --store "$STORE" --robots "$SMALL" --seed-wav examples/loop-100bpm.wav --chains 2
log learn learn --config "$WORK/small.toml" --store "$STORE" quad_05 hex_06
log sonify sonify quad_01 --config "$WORK/small.toml" --store "$STORE" --out "$WORK/quad_01.wav"
log calibrate calibrate "$WORK/small.toml" --store "$STORE" --write "$WORK/calibrated.toml"
log analyze analyze --store "$STORE"
log status status configs/quick.toml --store "$STORE"
"$PY" scripts/fingerprint.py record "$STORE" "$WORK/fingerprint.json"
if [[ "${1:-}" == "--record" ]]; then
  cp "$WORK/fingerprint.json" "$BASELINE"
  cp "$WORK/outputs.txt" "$OUTPUTS"
  echo "recorded $BASELINE and $OUTPUTS"
else
  "$PY" scripts/fingerprint.py compare "$BASELINE" "$WORK/fingerprint.json"
  if diff -u "$OUTPUTS" "$WORK/outputs.txt" > "$WORK/outputs.diff"; then
    echo "outputs identical"
  else
    cat "$WORK/outputs.diff"
    echo "outputs differ"
    exit 1
  fi
fi
