#!/usr/bin/env bash
# Reproduction across CPUs: a frame is the same bit for bit on any x86-64 machine.
#
# usage: qemu_repro.sh SYNMOV [WORKDIR]
#
# Renders a few frames of the built-in museum with every channel (software backend) and
# simulates 20 s of its crowd, natively and under qemu-x86_64 (user mode) with two CPU models:
# one without AVX/FMA (the tile rasterizer's scalar kernel, libm's and Embree's SSE paths) and
# one with AVX2+FMA (the AVX2 tile kernels, emulated by TCG). Every output file must equal the
# native one: PNG, JSON and CSV byte for byte (SHA-256), EXR depth by its pixels (`iinfo --hash`,
# a SHA-1 of the pixel data: the EXR header holds the write time). qemu's `-d in_asm` log of each
# render shows which tile kernel ran (tile_fma or tile_generic, function names in the binary's
# symbol table), so the test fails if a model does not take the path it is there for.
#
# WORKDIR (default: a new temporary folder) receives native/ and one folder per model; it is
# emptied first. Exit status: 0 all identical, 1 a difference or a failed check, 2 bad usage,
# 77 skipped (qemu-x86_64 or iinfo missing, or the host is not x86-64).
set -euo pipefail

QEMU=${QEMU:-qemu-x86_64}
CPU_BASELINE=${SYNMOV_REPRO_CPU_BASELINE:-Nehalem}  # SSE4.2, no AVX, no FMA
CPU_AVX2=${SYNMOV_REPRO_CPU_AVX2:-Haswell}          # AVX2 + FMA3 (TCG emulates both since 7.2)
FRAMES=100:102  # people are in view of three of the four cameras, and cast shadows
RENDER_ARGS=(render --frames "$FRAMES" --channels "rgb,depth,instance,object,shadow,labels"
             --size 160x120 --threads 2 --quiet --bake-cache "")  # every run bakes its own light
SIM_ARGS=(simulate --duration 20)
# Symbols of the two tile kernels (raster/src/tile.cpp), as qemu's in_asm log names them.
SYM_AVX2=_ZN6synmov6raster12_GLOBAL__N_18tile_fma
SYM_SCALAR=_ZN6synmov6raster12_GLOBAL__N_112tile_generic

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: $0 SYNMOV [WORKDIR]" >&2
  exit 2
fi
synmov=$(realpath "$1")
[ -x "$synmov" ] || { echo "qemu_repro: $1 is not an executable" >&2; exit 2; }
skip() {
  echo "qemu_repro: SKIP: $*"
  exit 77
}
[ "$(uname -m)" = x86_64 ] || skip "the host is $(uname -m), not x86_64"
command -v "$QEMU" >/dev/null ||
  skip "$QEMU not found (Debian: apt-get install qemu-user; scripts/install-deps.sh does it)"
command -v iinfo >/dev/null ||
  skip "iinfo not found (Debian: apt-get install openimageio-tools; scripts/install-deps.sh does it)"
if [ $# -eq 2 ]; then
  work=$2
  rm -rf "$work"
  mkdir -p "$work"
else
  work=$(mktemp -d)
fi
work=$(realpath "$work")
echo "qemu_repro: $synmov -> $work"
echo "qemu_repro: $("$QEMU" --version | head -n1); models $CPU_BASELINE (no AVX) and $CPU_AVX2 (AVX2+FMA)"

fail() {  # to stderr, so that it shows from inside $(...) and pipes
  echo "qemu_repro: FAIL: $*" >&2
  exit 1
}

# run NAME [QEMU ARGS...]: the render and the simulation into $work/NAME, timed. Under qemu the
# render's translated code is logged to $work/NAME.in_asm.log.
run() {
  local name=$1
  shift
  local t0=$SECONDS
  local render_prefix=("$@")
  [ $# -eq 0 ] || render_prefix+=(-d in_asm -D "$work/$name.in_asm.log")
  mkdir -p "$work/$name"
  "${render_prefix[@]}" "$synmov" "${RENDER_ARGS[@]}" --out "$work/$name/render" \
    >"$work/$name/render.log" 2>&1 ||
    { cat "$work/$name/render.log"; fail "$name: render failed"; }
  "$@" "$synmov" "${SIM_ARGS[@]}" --out "$work/$name/simulate" >"$work/$name/simulate.log" 2>&1 ||
    { cat "$work/$name/simulate.log"; fail "$name: simulate failed"; }
  echo "qemu_repro: $name: render and simulate in $((SECONDS - t0)) s"
}

# hashes DIR: "HASH PATH" for every file under DIR, sorted by path.
hashes() {
  local dir=$1 f h
  (
    cd "$dir"
    find . -type f | LC_ALL=C sort | while read -r f; do
      case $f in
        *.exr) h=$(iinfo --hash "$f" | sed -n 's/.*SHA-1: \([0-9A-F]*\).*/pixels-sha1:\1/p') ;;
        *) h=sha256:$(sha256sum <"$f" | cut -d' ' -f1) ;;
      esac
      [ -n "${h#*:}" ] || fail "cannot hash $dir/$f"
      echo "$h ${f#./}"
    done
  )
}

start=$SECONDS
run native

# max_value IMAGE: the largest pixel value of a one-channel integer image.
max_value() {
  local m
  m=$(iinfo --stats "$1" | sed -n 's/.*Stats Max: \([0-9]*\).*/\1/p')
  [ -n "$m" ] || fail "cannot read $1"
  echo "$m"
}

# People must be in view (instance ids) and cast shadows, or the frames pin little.
with_people=0 with_shadows=0 images=0
for f in "$work"/native/render/*/instance/*.png; do
  images=$((images + 1))
  people=$(max_value "$f")
  shadows=$(max_value "${f/\/instance\//\/shadow\/}")
  [ "$people" -eq 0 ] || with_people=$((with_people + 1))
  [ "$shadows" -eq 0 ] || with_shadows=$((with_shadows + 1))
done
echo "qemu_repro: people in view in $with_people of $images images, shadows in $with_shadows"
[ "$with_people" -gt 0 ] || fail "no person in view in frames $FRAMES: choose other frames"
[ "$with_shadows" -gt 0 ] || fail "no shadow of a person in frames $FRAMES: choose other frames"
hashes "$work/native" | grep -v '\.log$' >"$work/native.hashes"

# The binary must name its tile kernels, or the in_asm check below cannot tell them apart.
symbols=$(nm "$synmov" | grep -c -e "$SYM_AVX2" -e "$SYM_SCALAR" || true)
[ "$symbols" -eq 2 ] ||
  fail "$synmov has no symbols $SYM_AVX2 / $SYM_SCALAR (stripped, or the kernels renamed?)"

differ=0
for model in "$CPU_BASELINE" "$CPU_AVX2"; do
  log=$work/$model.in_asm.log
  # -d in_asm logs each guest block when it is first translated, named by its symbol.
  run "$model" "$QEMU" -cpu "$model"
  n_avx2=$(grep -c "^IN: $SYM_AVX2" "$log" || true)
  n_scalar=$(grep -c "^IN: $SYM_SCALAR" "$log" || true)
  rm -f "$log"  # tens of MB
  echo "qemu_repro: $model: translated blocks of tile_fma $n_avx2, of tile_generic $n_scalar"
  if [ "$model" = "$CPU_AVX2" ]; then
    if [ "$n_avx2" -eq 0 ] || [ "$n_scalar" -ne 0 ]; then
      fail "$model did not take the AVX2 tile kernel (qemu older than 7.2 has no AVX2 in TCG)"
    fi
  elif [ "$n_avx2" -ne 0 ] || [ "$n_scalar" -eq 0 ]; then
    fail "$model did not take the scalar tile kernel"
  fi
  hashes "$work/$model" | grep -v '\.log$' >"$work/$model.hashes"
  # Per file: same, DIFFERENT, or present on one side only.
  same=0
  while read -r path; do
    a=$(awk -v p="$path" '$2 == p {print $1}' "$work/native.hashes")
    b=$(awk -v p="$path" '$2 == p {print $1}' "$work/$model.hashes")
    if [ -z "$a" ]; then
      echo "  $model  ONLY UNDER QEMU  $path"
      differ=$((differ + 1))
    elif [ -z "$b" ]; then
      echo "  $model  MISSING          $path"
      differ=$((differ + 1))
    elif [ "$a" = "$b" ]; then
      echo "  $model  same             $path"
      same=$((same + 1))
    else
      echo "  $model  DIFFERENT        $path  native $a  $model $b"
      differ=$((differ + 1))
    fi
  done < <(cat "$work/native.hashes" "$work/$model.hashes" | cut -d' ' -f2- | LC_ALL=C sort -u)
  echo "qemu_repro: $model: $same files identical to native"
done

echo "qemu_repro: $((SECONDS - start)) s in all"
[ "$differ" -eq 0 ] || fail "$differ file(s) differ from the native run (listed above)"
echo "qemu_repro: PASS: every file identical on the native CPU, $CPU_BASELINE and $CPU_AVX2"
