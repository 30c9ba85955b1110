#!/usr/bin/env bash
# Sharded `synmov dataset` on this machine (docs/scale-out.md): throughput of one process, of
# the same work as 1 shard + merge and as 2 shards run side by side + merge, the cost of the
# plan's simulate job (synmov simulate with and without --checkpoint-every), and the cost of a
# shard that starts late in the sequence with a checkpoint against one without (it steps the
# crowd from frame 0 to its first frame).
#
# usage: bench/shard/shard_bench.sh SYNMOV_BIN [WORK_DIR]
# Environment: FRAMES (default 300:340), SIZE (320x240), CAMERAS (cam_entrance,cam_egypt),
# CORES (default nproc: threads of the one process; each of 2 shards gets CORES / 2).
# Prints one line per figure; every sharded result is checked against the one-process bytes.
set -euo pipefail
synmov=$(readlink -f "${1:?usage: shard_bench.sh SYNMOV_BIN [WORK_DIR]}")
work=${2:-$(mktemp -d /tmp/synmov-shard-bench.XXXXXX)}
mkdir -p "$work"
frames=${FRAMES:-300:340}
size=${SIZE:-320x240}
cameras=${CAMERAS:-cam_entrance,cam_egypt}
cores=${CORES:-$(nproc)}
half=$(( cores / 2 > 0 ? cores / 2 : 1 ))
first=${frames%%:*}
last=${frames##*:}
images=$(( (last - first) * $(tr ',' '\n' <<<"$cameras" | wc -l) ))
args=(--frames "$frames" --cameras "$cameras" --size "$size" --format all --quiet)
now() { date +%s.%N; }
rate() { awk -v n="$1" -v a="$2" -v b="$3" 'BEGIN { printf "%.2f s, %.2f images/s", b - a, n / (b - a) }'; }

# Warm the bake cache: the first run bakes lightmaps, which no shard of a real run repeats.
"$synmov" dataset --frames "$first:$((first + 1))" --cameras "$cameras" --size "$size" \
  --format cdnet --quiet --out "$work/warm" >/dev/null
rm -rf "$work/warm"

rm -rf "$work/one"
t0=$(now); "$synmov" dataset "${args[@]}" --threads "$cores" --out "$work/one"; t1=$(now)
echo "one process, $cores threads: $images images in $(rate "$images" "$t0" "$t1")"

rm -rf "$work/s1"
t0=$(now)
"$synmov" dataset "${args[@]}" --threads "$cores" --out "$work/s1" --shard 0/1
"$synmov" dataset merge --quiet "$work/s1"
t1=$(now)
cmp "$work/one/manifest.sha256" "$work/s1/manifest.sha256"
echo "1 shard + merge, $cores threads: $(rate "$images" "$t0" "$t1")"

rm -rf "$work/s2"
t0=$(now)
"$synmov" dataset "${args[@]}" --threads "$half" --out "$work/s2" --shard 0/2 &
a=$!
"$synmov" dataset "${args[@]}" --threads "$half" --out "$work/s2" --shard 1/2 &
b=$!
wait $a
wait $b
tm=$(now)
"$synmov" dataset merge --quiet "$work/s2"
t1=$(now)
cmp "$work/one/manifest.sha256" "$work/s2/manifest.sha256"
echo "2 shards side by side ($half threads each) + merge: $(rate "$images" "$t0" "$t1")" \
  "(merge $(awk -v a="$tm" -v b="$t1" 'BEGIN { printf "%.2f", b - a }') s)"

# The owner of item 0 (shard 0/1 of frames F .. F): the world's set-up plus posing every frame
# from 0 (it writes people.csv from frame 0), so no checkpoint shortens it.
for f in 0 250 1000 2500; do
  rm -rf "$work/start"
  t0=$(now)
  "$synmov" dataset --frames "$f:$((f + 1))" --cameras "${cameras%%,*}" --size "$size" \
    --format cdnet --threads 1 --quiet --out "$work/start" --shard 0/1
  t1=$(now)
  awk -v f="$f" -v a="$t0" -v b="$t1" \
    'BEGIN { printf "owner of item 0 at frame %d (%.0f s of crowd, every frame posed): %.2f s\n", f, f / 25, b - a }'
done
# The plan's simulate job: 400 s of crowd, with and without a checkpoint every 10 s.
rm -rf "$work/sim0" "$work/sim"
t0=$(now); "$synmov" simulate --duration 400 --quiet --out "$work/sim0"; t1=$(now)
"$synmov" simulate --duration 400 --checkpoint-every 10 --quiet --out "$work/sim"; t2=$(now)
awk -v a="$t0" -v b="$t1" -v c="$t2" -v n="$(ls "$work/sim/checkpoints" | wc -l)" \
  -v kb="$(du -sk "$work/sim/checkpoints" | cut -f1)" 'BEGIN {
  printf "simulate 400 s of crowd: %.2f s (%.0fx real time); with %d checkpoints (every 10 s, %d KiB): %.2f s (%.0fx)\n",
    b - a, 400 / (b - a), n, kb, c - b, 400 / (c - b) }'

# A shard whose first frame is F (shard 1/2 of frames F-1 .. F, one camera: it owns frame F and
# does not write the people of frames 0 .. F-1): from the checkpoint of frame F, and without.
for f in 250 2500 10000; do
  rm -rf "$work/late" "$work/late-ck"
  t0=$(now)
  "$synmov" dataset --frames "$((f - 1)):$((f + 1))" --cameras "${cameras%%,*}" --size "$size" \
    --format cdnet --threads 1 --quiet --out "$work/late" --shard 1/2
  t1=$(now)
  "$synmov" dataset --frames "$((f - 1)):$((f + 1))" --cameras "${cameras%%,*}" --size "$size" \
    --format cdnet --threads 1 --quiet --out "$work/late-ck" --shard 1/2 \
    --checkpoints "$work/sim/checkpoints"
  t2=$(now)
  cmp "$work/late/.shards/1-of-2/manifest.sha256" "$work/late-ck/.shards/1-of-2/manifest.sha256"
  awk -v f="$f" -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN {
    printf "shard starting at frame %d (%.0f s of crowd): %.2f s without a checkpoint, %.2f s from its checkpoint (%.2fx)\n",
      f, f / 25, b - a, c - b, (b - a) / (c - b) }'
done
rm -rf "$work/one" "$work/s1" "$work/s2" "$work/start" "$work/sim0" "$work/sim" "$work/late" \
  "$work/late-ck"
