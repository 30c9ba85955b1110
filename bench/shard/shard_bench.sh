#!/usr/bin/env bash
# Sharded `synmov dataset` on this machine (docs/scale-out.md): throughput of one process, of
# the same work as 1 shard + merge and as 2 shards run side by side + merge, and the cost of a
# shard that starts without a checkpoint (it simulates the crowd up to its first frame).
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

# A shard without a checkpoint: one image at frame F costs the world's set-up plus simulating
# F frames (people_at steps the crowd; the frames are not posed).
for f in 0 250 1000 2500; do
  rm -rf "$work/start"
  t0=$(now)
  "$synmov" dataset --frames "$f:$((f + 1))" --cameras "${cameras%%,*}" --size "$size" \
    --format cdnet --threads 1 --quiet --out "$work/start" --shard 0/1
  t1=$(now)
  awk -v f="$f" -v a="$t0" -v b="$t1" \
    'BEGIN { printf "shard starting at frame %d (%.0f s of crowd) without a checkpoint: %.2f s\n", f, f / 25, b - a }'
done
rm -rf "$work/one" "$work/s1" "$work/s2" "$work/start"
