#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, ASan + UBSan) into build-fuzz/ and runs each
# for a bounded time from its seed corpus and its regressions. CI runs it as its fuzz stage.
#   tools/fuzz.sh [--ci] [--seconds S] [--jobs J] [--runs N] [--targets "dbc candump ..."] [--build-only]
#     --ci         CI mode: each target starts from its committed seeds and regressions only, with a
#                  fixed -seed of its own (the checksum of its name), so that every clean CI run tries
#                  the same inputs first and passes or fails the same way; a longer per-input timeout
#                  (--timeout) and an input that timed out is run again alone to tell a hang from a
#                  stall of a loaded machine. New bugs are looked for without --ci (a random seed, the
#                  corpus grown by earlier runs), in the long run: --runs 1000000 --seconds 0.
#     --seconds S  time per target (default 20)
#     --jobs J     targets run side by side (default: the number of cores)
#     --runs N     stop each target after N executions instead (the long run: --runs 1000000)
#     --timeout T  seconds one input may take before it is a hang (default 10; 30 with --ci)
# Each target's growing corpus stays in build-fuzz/corpus/NAME (the committed seeds are never
# changed); an input that crashes a target is kept in build-fuzz/crashes/NAME/ and the run fails:
# fix the bug, then add the input to tests/fuzz/regressions/NAME/ (ctest replays it for ever after).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=20
runs=-1
jobs=$(nproc)
targets=""
build_only=0
ci=0
timeout=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --targets) targets=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --ci) ci=1; shift ;;
    --build-only) build_only=1; shift ;;
    *) echo "tools/fuzz.sh: unknown option '$1' (see the comment at the top of the script)" >&2; exit 2 ;;
  esac
done
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
if [ -z "$timeout" ]; then
  timeout=10
  [ "$ci" = 1 ] && timeout=30
fi
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
t0=$(date +%s)
cmake -S . -B "$BUILD_DIR" -DARMTRACK_FUZZ=ON -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" >"$BUILD_DIR/build.log" 2>&1 || { tail -50 "$BUILD_DIR/build.log"; exit 1; }
echo "fuzz: targets built in $(( $(date +%s) - t0 )) s"
[ "$build_only" = 1 ] && exit 0
if [ -z "$targets" ]; then
  targets=$(cd tests/fuzz/corpus && ls)
fi
corpus_root="$BUILD_DIR/corpus"
[ "$ci" = 1 ] && corpus_root="$BUILD_DIR/corpus-ci"
rm -rf "$BUILD_DIR/logs"
[ "$ci" = 1 ] && rm -rf "$corpus_root" "$BUILD_DIR/crashes"
mkdir -p "$BUILD_DIR/logs"
# run_one NAME: fuzzes NAME into its log; a timed-out input is then run again alone (rerun_timeouts).
run_one() {
  local name=$1 corpus="$corpus_root/$1" crashes="$BUILD_DIR/crashes/$1/"
  mkdir -p "$corpus" "$crashes"
  local inputs=("$corpus" "tests/fuzz/corpus/$name")
  [ -d "tests/fuzz/regressions/$name" ] && inputs+=("tests/fuzz/regressions/$name")
  # Inputs up to 4 KiB, or as large as the largest seed (an MCAP file carries its schemas).
  local max_len seed=()
  max_len=$(find "tests/fuzz/corpus/$name" -type f -printf '%s\n' | sort -n | tail -1)
  [ "${max_len:-0}" -lt 4096 ] && max_len=4096
  [ "$ci" = 1 ] && seed=(-seed="$(printf %s "$name" | cksum | cut -d' ' -f1)")
  # A target's own libFuzzer flags, as OSS-Fuzz takes them: tests/fuzz/targets/NAME.options, lines
  # "key = value" under [libfuzzer] (each says why in a comment).
  local extra=() key value
  if [ -f "tests/fuzz/targets/$name.options" ]; then
    while IFS='=' read -r key value; do
      key=$(echo "$key" | tr -d ' ') value=$(echo "$value" | tr -d ' ')
      case "$key" in '' | '#'* | '['*) continue ;; esac
      extra+=("-$key=$value")
    done <"tests/fuzz/targets/$name.options"
  fi
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD_DIR/bin/armtrack-fuzz-$name" -max_total_time="$seconds" -runs="$runs" -timeout="$timeout" \
    -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$crashes" "${seed[@]}" "${extra[@]}" \
    "${inputs[@]}" >"$BUILD_DIR/logs/$name.log" 2>&1 || true
}
# An input that timed out while other targets ran beside it is run again alone, with the same
# timeout: a hang times out again and stays a failure; one that now finishes was a stall of the
# loaded machine, and is renamed stall-* (kept, reported, not a failure).
rerun_timeouts() {
  local name=$1 f
  for f in "$BUILD_DIR/crashes/$name"/timeout-*; do
    [ -e "$f" ] || continue
    if ASAN_OPTIONS=detect_leaks=1 "$BUILD_DIR/bin/armtrack-fuzz-$name" -timeout="$timeout" -runs=1 "$f" \
      >>"$BUILD_DIR/logs/$name.rerun.log" 2>&1; then
      mv "$f" "$BUILD_DIR/crashes/$name/stall-${f##*/timeout-}"
      echo "fuzz: $name: $f timed out beside other targets but finished alone: a stall, not a hang" >&2
    fi
  done
}
export -f run_one
export BUILD_DIR seconds runs timeout ci corpus_root
echo "$targets" | tr ' ' '\n' | grep -v '^$' | xargs -P "$jobs" -I{} bash -c 'run_one {}'
for name in $targets; do rerun_timeouts "$name"; done
failed=0
printf "%-20s %10s %9s %8s %8s %7s\n" target executions exec/s corpus crashes stalls
for name in $targets; do
  log="$BUILD_DIR/logs/$name.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  corpus=$(find "$corpus_root/$name" -type f | wc -l)
  # crash-, leak-, timeout- and oom- inputs fail the run; a slow-unit- one (a unit that took over
  # 10 s) and a stall- one (see rerun_timeouts) are kept but do not.
  crashes=$(find "$BUILD_DIR/crashes/$name" -type f ! -name 'slow-unit-*' ! -name 'stall-*' | wc -l)
  stalls=$(find "$BUILD_DIR/crashes/$name" -type f -name 'stall-*' | wc -l)
  printf "%-20s %10s %9s %8s %8s %7s\n" "$name" "${execs:-0}" "${rate:-0}" "$corpus" "$crashes" "$stalls"
  if [ "$crashes" -gt 0 ] || [ -z "$execs" ] || [ "$execs" = 0 ]; then
    failed=1
    echo "fuzz: $name failed; its log: $log" >&2
    grep -a -m5 -E 'ERROR|fuzz check failed|runtime error' "$log" >&2 || tail -20 "$log" >&2
  fi
done
echo "fuzz: done in $(( $(date +%s) - t0 )) s"
exit $failed
