#!/usr/bin/env bash
# Re-make the PSINS golden outputs of tests/test_psins.py: for each plan, `uuvgen generate
# --model psins --psins-script` writes NAME.m here, the real PSINS toolbox runs it under GNU
# Octave, and every 10th second of its avp is kept (NAME_golden.npz; the full .mat is not).
# Needs octave-cli and PSINS (`make psins`, or PSINS_ROOT pointing at a PSINS folder).
# Usage: tests/data/psins/make_golden.sh [UUVGEN]      (from anywhere; default: the repo's .venv)
set -euo pipefail
D=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$D/../../.." && pwd)
U=${1:-$REPO/.venv/bin/uuvgen}
PY=$(dirname "$U")/python
R=${PSINS_ROOT:-$REPO/.psins}
[ -f "$R/base/base1/trjsimu.m" ] || { echo "no PSINS at $R (make psins, or set PSINS_ROOT)" >&2; exit 2; }
cd "$REPO"   # the scripts name their plan relative to the repository
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
# name | mission | generate flags
while read -r name mission flags; do
  $U generate "$mission" --model psins --imu none $flags -o "$W/$name.h5" \
     --psins-script "$D/$name.m" --force -q
  octave-cli --no-gui --norc --eval "addpath('$R'); addpath(genpath('$R/base')); run('$D/$name.m')"
  "$PY" - "$D/${name}_psins.mat" "$D/${name}_golden.npz" <<'PYEOF'
import sys, numpy as np, scipy.io as sio
s = sio.loadmat(sys.argv[1])
avp, ts = s["avp"], float(s["ts"].squeeze())
keep = max(1, round(10.0 / ts))                    # every 10 s of PSINS's avp rows
np.savez_compressed(sys.argv[2], avp=avp[keep - 1::keep], ts=ts, t0=float(s["t0"].squeeze()),
                    rows=len(avp), every=keep)
PYEOF
  rm -f "$D/${name}_psins.mat"
done <<LIST
table3 missions/table3.yaml --rate 10 --transition 5
combo tests/data/psins/combo.yaml --transition 4
trialg tests/data/psins/trialg.yaml
LIST
