#!/usr/bin/env bash
# Runs `synmov render` on every hostile input in cases/ and checks, for each: the exact message
# on stderr (expected.tsv: file name, tab, the message, or OK for a scene that must render), an
# exit status of 0, 1 or 2 (no crash, no abort), an end within 10 s (no hang), and that nothing
# was written outside the output folder: the sandbox that holds --out has nothing else in it
# afterwards, and nothing appeared next to the cases. Then every line of options.tsv: a
# command line that must be refused (exit 1 or 2) with the exact first line, writing nothing.
#   run_corpus.sh SYNMOV_EXE WORK_DIR            check (the CTest test)
#   run_corpus.sh SYNMOV_EXE WORK_DIR --record   print "name<TAB>message" for review
set -u
exe=$1
work=$2
record=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
cd "$here" || exit 1
rm -rf "$work" && mkdir -p "$work" || exit 1
declare -A expected
while IFS=$'\t' read -r name message; do
  expected[$name]=$message
done < expected.tsv
corpus_before=$(ls -a . cases | md5sum)
failures=0
count=0
fail() {
  echo "FAIL $1: $2"
  failures=$((failures + 1))
}
for f in cases/*.json; do
  name=$(basename "$f")
  count=$((count + 1))
  sandbox=$work/sandbox
  rm -rf "$sandbox" && mkdir -p "$sandbox"
  timeout 10 "$exe" render "$f" --frames 0:1 --size 32x24 --threads 1 --quiet \
    --out "$sandbox/out" > "$work/stdout" 2> "$work/stderr"
  rc=$?
  if [ "$rc" -eq 0 ]; then got=OK; else got=$(cat "$work/stderr"); fi
  if [ -n "$record" ]; then
    printf '%s\t%s\n' "$name" "$got"
    continue
  fi
  [ "$rc" -eq 124 ] && { fail "$name" "still running after 10 s"; continue; }
  [ "$rc" -gt 2 ] && fail "$name" "exit status $rc (crash or abort): $got"
  [ "$(printf '%s' "$got" | wc -l)" -eq 0 ] || fail "$name" "message spans several lines"
  if [ -z "${expected[$name]+set}" ]; then
    fail "$name" "not in expected.tsv (message: $got)"
  elif [ "$got" != "${expected[$name]}" ]; then
    fail "$name" "message differs"
    echo "  expected: ${expected[$name]}"
    echo "  got:      $got"
  fi
  # Only --out may appear in the sandbox, and only for a scene that rendered.
  others=$(ls -A "$sandbox" | grep -vx out)
  [ -n "$others" ] && fail "$name" "wrote outside --out: $others"
  if [ "$rc" -ne 0 ] && [ -e "$sandbox/out" ]; then fail "$name" "refused but created --out"; fi
  if [ "$rc" -eq 0 ] && find "$sandbox/out" -name '.*.tmp-*' | grep -q .; then
    fail "$name" "left a temporary"
  fi
done
[ -n "$record" ] && exit 0
# Options: options.tsv holds "command and arguments<TAB>first line of stderr"; --out goes right
# after the command word so that a value-less option can come last.
while IFS=$'\t' read -r args message; do
  count=$((count + 1))
  sandbox=$work/sandbox
  rm -rf "$sandbox" && mkdir -p "$sandbox"
  read -r -a words <<< "$args"
  (cd "$sandbox" && timeout 10 "$exe" "${words[0]}" --out "$sandbox/out" "${words[@]:1}" \
    > "$work/stdout" 2> "$work/stderr")
  rc=$?
  got=$(head -n 1 "$work/stderr")
  [ "$rc" -eq 124 ] && { fail "$args" "still running after 10 s"; continue; }
  [ "$rc" -eq 1 ] || [ "$rc" -eq 2 ] || fail "$args" "exit status $rc, expected 1 or 2"
  if [ "$got" != "$message" ]; then
    fail "$args" "message differs"
    echo "  expected: $message"
    echo "  got:      $got"
  fi
  [ -z "$(ls -A "$sandbox")" ] || fail "$args" "wrote files: $(ls -A "$sandbox")"
done < options.tsv
[ "$(ls -a . cases | md5sum)" = "$corpus_before" ] || fail corpus "files appeared next to the cases"
for name in "${!expected[@]}"; do
  [ -e "cases/$name" ] || fail "$name" "in expected.tsv but not in cases/"
done
echo "$count hostile inputs, $failures failures"
[ "$failures" -eq 0 ]
