#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite, one build per stage:
#  1. g++ Release: every module's doctest suite, the golden checks and the qemu reproduction
#     (ctest, all of it), with the benchmarks built;
#  2. g++ Debug with _GLIBCXX_ASSERTIONS (SYNMOV_GLIBCXX_ASSERTIONS): the suite again, so the
#     golden references (golden_refs_*) come out of unoptimised code and every checked
#     libstdc++ access holds;
#  3. clang++ Release, benchmarks built: the suite again, golden references included, so
#     neither the code nor a frame depends on the compiler;
#  4. g++ with AddressSanitizer + UndefinedBehaviorSanitizer (SYNMOV_SANITIZE), -O1: the suite,
#     halting on the first report, leak checking on (tests/sanitizers/lsan.supp: Mesa only);
#  5. clang with libFuzzer + ASan/UBSan: each fuzzer for a bounded time (ctest -L fuzz).
# The qemu reproduction (label repro) runs in stage 1 only; it compares whole runs of the
# program across CPU models and would take many minutes under a sanitizer. The Python read-back
# tests (label python: file formats read with OpenCV and numpy, the Python module) run in the
# optimised stages 1 and 3: at -O0 they take minutes and check nothing the Debug build changes
# (its libstdc++ assertions are exercised by the C++ suites).
# The Slurm test (label slurm: its own slurmctld and slurmd) also runs in stage 1 only: it tests
# the plan and the scheduler's handling, which no compiler or sanitizer changes; the shard code it
# runs is covered in the optimised stages by tests/python/test_dataset_shards.py.
# Exits non-zero on the first failing stage; prints each stage's time and the total.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc)
start=$SECONDS
# A compiler cache, where there is one, makes reruns cheap; a clean clone works without it.
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
timings=()

# stage NAME BUILD_DIR CTEST_ARGS TARGETS -- CMAKE_ARGS...: configure, build TARGETS (empty:
# everything), run ctest with CTEST_ARGS; records the stage's time.
stage() {
  local name=$1 dir=$2 ctest_args=$3 targets=$4 t0=$SECONDS
  shift 5
  echo "== $name: build and test ($dir)"
  cmake -S . -B "$dir" -G Ninja "${launcher[@]}" "$@" >/dev/null
  # shellcheck disable=SC2086  # targets is a list of target names
  cmake --build "$dir" -j"$jobs" ${targets:+--target $targets}
  local tb=$SECONDS
  # shellcheck disable=SC2086  # ctest_args is a list of options
  ctest --test-dir "$dir" -j"$jobs" --output-on-failure --timeout 900 $ctest_args
  timings+=("$(printf '%-34s %5d s (build %d s, tests %d s)' "$name" $((SECONDS - t0)) \
    $((tb - t0)) $((SECONDS - tb)))")
  echo "== $name: passed in $((SECONDS - t0)) s"
}

stage "g++ Release" build/ci-gcc "" "" -- \
  -DCMAKE_BUILD_TYPE=Release -DSYNMOV_BUILD_BENCH=ON
stage "g++ Debug + _GLIBCXX_ASSERTIONS" build/ci-debug "-LE repro|python|slurm" "" -- \
  -DCMAKE_BUILD_TYPE=Debug -DSYNMOV_GLIBCXX_ASSERTIONS=ON -DSYNMOV_BUILD_BENCH=OFF
stage "clang++ Release" build/ci-clang "-LE repro|slurm" "" -- \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DSYNMOV_BUILD_BENCH=ON
# -O1: a fraction of -O0's run time under ASan, and the stacks still name every frame.
stage "g++ ASan + UBSan" build/ci-asan "-LE repro|fuzz|slurm" "" -- \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="-O1 -g" -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DSYNMOV_SANITIZE=address,undefined -DSYNMOV_BUILD_BENCH=OFF
stage "clang libFuzzer: bounded fuzzing" build/ci-fuzz "-L fuzz" \
  "scene_loader_fuzz md3_fuzz options_fuzz score_files_fuzz" -- \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DSYNMOV_BUILD_FUZZ=ON -DSYNMOV_BUILD_TESTS=OFF -DSYNMOV_BUILD_BENCH=OFF \
  -DSYNMOV_WITH_GL=OFF -DSYNMOV_WITH_EMBREE=OFF

echo "== stage times"
printf '   %s\n' "${timings[@]}"
echo "== all test stages passed in $((SECONDS - start)) s"
