#!/usr/bin/env bash
# texflat batch --slurm on a real one-node Slurm (Debian's slurmctld, slurmd, slurm-client,
# munge; started as root in a temporary folder): a 4-shard array over 20 assets (the
# repository's models, generated grids and one bad file) with its collect job, then a
# second array cancelled mid-way and resubmitted, which must redo only what was missing.
# Usage: slurm_array_test.sh TEXFLAT SOURCE_DIR [SHARED_DIR]. Exit 77 (skipped) only where
# Slurm cannot run: not root, or the packages absent and not installable.
set -euo pipefail
texflat=$1 source=$2 shared=${3:-$source/../shared}
here=$(cd "$(dirname "$0")" && pwd)

fail() { keep=1; echo "slurm_array_test: FAILED: $*" >&2; exit 1; }
step() { echo "slurm_array_test: $*" >&2; }

if [ "$(id -u)" -ne 0 ]; then echo "slurm_array_test: skipped: needs root to start slurmctld and slurmd" >&2; exit 77; fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null ||
   ! command -v munged >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge \
    >/dev/null 2>&1 || { echo "slurm_array_test: skipped: slurmctld slurmd slurm-client munge cannot be installed" >&2; exit 77; }
fi

work=$(mktemp -d /tmp/texflat_slurm.XXXXXX)
. "$here/one_node_slurm.sh"
cleanup() {
  slurm_stop
  if [ "${keep:-0}" = 1 ]; then echo "slurm_array_test: kept $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT
trap 'keep=1' ERR
slurm_start "$work/slurm" || fail "the one-node cluster did not start (logs above)"
step "cluster up ($(sinfo -h -o '%N %c CPUs'))"

# 20 assets: 4 of data/models, 15 generated bumps of 8..22 squares a side, 1 bad (NaN coordinates).
mkdir -p "$work/assets"
python3 "$here/make_bumps.py" 15 "$work/assets"
{
  for m in rabbit.off cat.off BoxTextured/BoxTextured.gltf Duck/Duck.gltf; do
    echo "{\"input\": \"$source/data/models/$m\"}"
  done
  for k in $(seq -w 0 14); do echo "{\"input\": \"assets/bump$k.obj\", \"output\": \"bumps/bump$k.glb\", \"resolution\": 256}"; done
  echo "{\"input\": \"$source/data/bad/generated/nan_coords.obj\"}"
} > "$work/m.jsonl"
[ "$(wc -l < "$work/m.jsonl")" -eq 20 ] || fail "the manifest should have 20 lines"

# Waits until none of the given jobs is pending or running (timeout $2 seconds).
wait_jobs() {
  local jobs=$1 limit=$2 t
  for t in $(seq $((limit * 2))); do
    [ -z "$(squeue -h -j "$jobs" 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  squeue >&2; fail "jobs $jobs still queued or running after $limit s"
}

# Submits manifest $1 into $2 with --max-running $3 and atlas size $4; prints "ARRAY COLLECT" job ids.
submit() {
  local line
  line=$("$texflat" batch --slurm "$1" -o "$2" --shards 4 --max-running "$3" --resolution "$4" -q) ||
    fail "texflat batch --slurm failed"
  echo "$line" | sed -n 's/^array job \([0-9]*\) (4 tasks), collect job \([0-9]*\)$/\1 \2/p'
}

count() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['counts'][sys.argv[2]])" "$1" "$2"; }

# --- 1: the whole manifest ---------------------------------------------------------------
start=$(date +%s.%N)
read -r array collect < <(submit "$work/m.jsonl" "$work/out" 4 512)
[ -n "$array" ] || fail "no job ids from texflat batch --slurm"
step "array $array, collect $collect"
wait_jobs "$array,$collect" 90
step "array and collect done in $(python3 -c "print(round($(date +%s.%N) - $start, 1))") s"
summary=$work/out/summary.json
[ -f "$summary" ] || { cat "$work"/out/slurm/*.out >&2; fail "the collect job wrote no summary.json"; }
for key in total:20 done:19 failed:1 missing:0 killed:0 timed_out:0; do
  got=$(count "$summary" "${key%%:*}")
  [ "$got" = "${key#*:}" ] || fail "summary.json counts.${key%%:*} is $got, expected ${key#*:}"
done
first=$(python3 -c "import json; a=json.load(open('$summary'))['assets'][0]; print(a['status'], a['output'])")
[ "$first" = "failed nan_coords.glb" ] || fail "the bad asset should come first in summary.json, got '$first'"
grep -q 'class="bad"' "$work/out/index.html" || fail "index.html does not mark the failure"
[ ! -e "$work/out/nan_coords.glb" ] || fail "the bad asset left an output"
[ "$(ls "$work"/out/results/*.jsonl | wc -l)" -eq 4 ] || fail "expected one results file per shard"
goods=$(python3 -c "import json; print(' '.join('$work/out/' + a['output'] for a in json.load(open('$summary'))['assets'] if a['status'] == 'done'))")
for g in $goods; do [ -s "$g" ] || fail "missing output $g"; done
if [ -x "$shared/tools/uveval/uveval" ]; then
  # shellcheck disable=SC2086
  "$shared/tools/uveval/uveval" --json --res 256 $goods > "$work/uveval.json" || fail "uveval failed on the outputs"
  python3 - "$work/uveval.json" <<'PY' || fail "uveval or the glTF-Validator found problems (above)"
import json, sys
files = json.load(open(sys.argv[1]))["files"]
bad = [(f["file"], f.get("error") or f["validation"]["numErrors"], f.get("total", {}).get("flippedTriangles"))
       for f in files if f.get("error") or f["validation"]["numErrors"] != 0 or f["total"]["flippedTriangles"] != 0]
assert len(files) == 19, f"uveval judged {len(files)} files"
if bad: print(bad, file=sys.stderr); sys.exit(1)
PY
  step "19 outputs pass uveval and the glTF-Validator"
else
  fail "no uveval at $shared/tools/uveval (pass SHARED_DIR)"
fi

# --- 2: one task cancelled mid-way, then the same command again ---------------------------
# 2048-texel atlases for every asset: slow enough (about a second each) that task 0 is still
# running when it is cancelled after its first result.
sed 's/, "resolution": 256//' "$work/m.jsonl" > "$work/m2.jsonl"
read -r array collect < <(submit "$work/m2.jsonl" "$work/out2" 1 2048)
[ -n "$array" ] || fail "no job ids from the second texflat batch --slurm"
step "array $array (one task at a time), cancelling task 0 after its first asset"
for t in $(seq 120); do
  [ -s "$work/out2/results/0-of-4.jsonl" ] && break
  sleep 0.25
done
[ -s "$work/out2/results/0-of-4.jsonl" ] || fail "task 0 wrote no result within 30 s"
scancel "${array}_0"
wait_jobs "$array,$collect" 90
before=$(cat "$work"/out2/results/*.jsonl | wc -l)
missing=$(count "$work/out2/summary.json" missing)
[ "$missing" -ge 1 ] || fail "cancelling task 0 mid-way left nothing missing (it finished first?)"
# The outputs that were complete before the resubmission: those whose batch record is final
# (not the pending one written before the output). A kill after an asset's final record but
# before its result line leaves it complete, yet missing from the summary; the resubmission
# rightly skips it too.
done_before=$(python3 - "$work/out2" <<'PY'
import json, os, sys
out = sys.argv[1]
def final(a):
    record = os.path.join(out, "records", a["output"] + ".json")
    return os.path.exists(record) and json.load(open(record)).get("input_sha256") != "pending"
assets = json.load(open(os.path.join(out, "summary.json")))["assets"]
print(sorted(a["output"] for a in assets if a["status"] == "done" or (a["status"] == "missing" and final(a))))
PY
)
step "cancelled: $missing missing, $before results"
read -r array collect < <(submit "$work/m2.jsonl" "$work/out2" 4 2048)
[ -n "$array" ] || fail "no job ids from the resubmission"
wait_jobs "$array,$collect" 90
python3 - "$work/out2" "$before" "$done_before" <<'PY' || fail "the resubmission did not redo exactly the missing assets"
import json, sys, glob, ast
out, before, done_before = sys.argv[1], int(sys.argv[2]), set(ast.literal_eval(sys.argv[3]))
lines = [json.loads(l) for f in sorted(glob.glob(out + "/results/*.jsonl")) for l in open(f)]
summary = json.load(open(out + "/summary.json"))
assert len(lines) >= before + 20, f"{len(lines) - before} results from the resubmission, expected 20"
new = sorted(lines[:], key=lambda r: r["finished_at"])[-20:]
ran = {r["output"] for r in new if r["status"] != "skipped"}
skipped = {r["output"] for r in new if r["status"] == "skipped"}
assert skipped == done_before, f"skipped {sorted(skipped)}, expected {sorted(done_before)}"
assert ran.isdisjoint(done_before) and len(ran) == 20 - len(done_before), f"ran {sorted(ran)}"
c = summary["counts"]
assert (c["total"], c["done"] + c["skipped"], c["failed"], c["missing"]) == (20, 19, 1, 0), c
print(f"slurm_array_test: resubmission ran {len(ran)} ({sorted(ran)}), skipped {len(skipped)}", file=sys.stderr)
PY
glbs=$(find "$work/out2" -name '*.glb' -not -path '*/records/*' | wc -l)
[ "$glbs" -eq 19 ] || fail "$glbs .glb files in the output folder, expected the 19 good assets'"
step "passed"
