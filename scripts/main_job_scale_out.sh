#!/bin/bash
# The wide Horde's main job against K (docs/scale-out.md): interleaved runs of K = 1 (1 and 2 threads) and
# K = 2 at 100,000 and 800,000 GVFs, one JSON line each (per-step p50 and p99 from the manifest, rank 0's
# communication per step, each rank's peak memory) to RESULTS (default results.jsonl). Needs 20 GB free.
#   scripts/main_job_scale_out.sh [RESULTS]
set -eu
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
B=${NEXTING_BUILD_DIR:-build}/apps/critterbot_nexting/critterbot_nexting
RESULTS=${1:-results.jsonl}
OUT=$(mktemp -d); trap 'rm -rf "$OUT"' EXIT
summ() { python3 - "$1" "$2" <<'PY'
import json,sys
m=json.load(open(sys.argv[1]+"/manifest.json"))
c=m["communication"]; s=m["steps"]
r={"config":sys.argv[2],"gvfs":m["gvf_count"],"ranks":m["ranks"],"threads":m["threads_per_rank"],"steps":s,
   "p50_us":m["step_time_us"]["p50"],"p99_us":m["step_time_us"]["p99"],"mean_us":m["step_time_us"]["mean"],
   "broadcast_us":1e6*c[0]["broadcast_seconds"]/s,"control_us":1e6*c[0]["step_control_seconds"]/s,
   "agreement_us":1e6*c[0]["agreement_seconds"]/s,"gathers":c[0]["gathers"],
   "gather_us_each":1e6*c[0]["gather_seconds"]/max(1,c[0]["gathers"]),
   "gather_bytes_each":sum(x["gather_bytes_sent"] for x in c)/max(1,c[0]["gathers"]),
   "broadcast_bytes_each":c[0]["broadcast_bytes"]/max(1,c[0]["broadcasts"]),
   "peak_rss_mb":[x["peak_rss_mb"] for x in c],"wall_s":m["wall_seconds"]}
print(json.dumps(r))
PY
}
go() { # name gvfs steps ranks threads
  local name=$1 p=$2 steps=$3 k=$4 t=$5
  if [ $k = 1 ]; then $B --gvfs $p --steps $steps --threads $t --no-weights --no-progress --out $OUT --name $name > $OUT/$name.log 2>&1
  else mpirun -np $k --bind-to none $B --gvfs $p --steps $steps --threads $t --no-weights --no-progress --out $OUT --name $name > $OUT/$name.log 2>&1; fi
  summ $OUT/$name "K$k/${t}t" >> $RESULTS
  rm -rf $OUT/$name
}
: > $RESULTS
for round in 1 2; do
  go p100k-k1t1-$round 100000 1000 1 1
  go p100k-k1t2-$round 100000 1000 1 2
  go p100k-k2-$round 100000 1000 2 1
done
for round in 1 2; do
  go p800k-k1t2-$round 800000 300 1 2
  go p800k-k2-$round 800000 300 2 1
done
