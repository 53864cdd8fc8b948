#!/bin/bash
# The live view's cost to learning (docs/live.md): 60,000 steps without --serve, with it, and with headless
# chromium showing the page; two rounds; prints each run's step-time p50, p99 and longest step.
B=${BUILD_DIR:-build}/apps/critterbot_nexting/critterbot_nexting
OUT=$(mktemp -d)
for round in 1 2; do
  $B --steps 60000 --no-analyze --no-progress --out $OUT --name plain$round > /dev/null 2>&1
  $B --steps 60000 --no-analyze --no-progress --out $OUT --name served$round --serve 127.0.0.1:1809$round > /dev/null 2>&1
  $B --steps 60000 --no-analyze --no-progress --out $OUT --name browser$round --serve 127.0.0.1:1819$round > /dev/null 2>&1 &
  pid=$!
  sleep 0.5
  timeout 60 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage http://127.0.0.1:1819$round/ > /dev/null 2>&1 &
  cpid=$!
  wait $pid
  kill $cpid 2>/dev/null; wait $cpid 2>/dev/null
done
OUT_DIR=$OUT python3 - <<'PY'
import os
import numpy as np
out = os.environ["OUT_DIR"]
for name in ["plain", "served", "browser"]:
    for r in (1, 2):
        t = np.load(f"{out}/{name}{r}/step_times_us.npy")[1000:]
        print(f"{name}{r}: steps {len(t)+1000}, p50 {np.median(t):.1f} us, p99 {np.percentile(t, 99):.1f} us, max {t.max():.0f} us")
PY
