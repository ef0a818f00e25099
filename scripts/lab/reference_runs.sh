#!/bin/bash
# Three short reference runs whose logs must not change when the engine is refactored (docs/architecture.md).
# Usage: scripts/lab/reference_runs.sh OUT_DIR   (venv active; a few minutes); compare the hashes it prints.
set -e
OUT=${1:?usage: scripts/lab/reference_runs.sh OUT_DIR}
mkdir -p "$OUT"
Q=${QDP:-qdp}
$Q train --task pendulum --method qdp-hrl --seeds 0 1 --total-steps 3000 --out $OUT/A --force --set td3.compile=false td3.hidden_dtype=float32 eval_every=1000 eval_episodes=2 > $OUT/A.log 2>&1
$Q train --task pendulum --method phrl --seeds 0 1 --total-steps 3000 --out $OUT/C --force --set td3.compile=false td3.hidden_dtype=float32 eval_every=1000 eval_episodes=2 advice.advisor_noise=0.1 advice.advisor_epsilon=0.1 advice.advisor_abstain=0.2 > $OUT/C.log 2>&1
$Q train --task lunarlander --method qdp-hrl --seeds 0 1 2 --total-steps 3000 --out $OUT/B --force --set eval_every=1000 eval_episodes=2 > $OUT/B.log 2>&1
${PYTHON:-python} - "$OUT" <<'PY'
import hashlib, sys, pandas as pd
from pathlib import Path
root = Path(sys.argv[1])
for run in ("A", "C", "B"):
    for f in sorted(f for name in ("episodes.csv", "evals.csv") for f in (root / run).glob(f"seed*/{name}")):
        t = pd.read_csv(f).drop(columns="wall_time")
        print(run, f.parent.name, f.name, hashlib.sha256(t.to_csv(index=False).encode()).hexdigest()[:16])
PY
