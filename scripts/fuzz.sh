#!/usr/bin/env bash
# scripts/fuzz.sh TARGET SECONDS [libFuzzer options...]
# Builds the libFuzzer targets with clang (ASan + UBSan, -DRTGS_FUZZ=ON) and runs one for
# SECONDS seconds. TARGET: ply, config, tum, replica or cli (see tests/fuzz/fuzz_checks.hpp).
#   RTGS_BUILD_DIR   fuzz build folder (default build/fuzz)
#   RTGS_JOBS        parallel build jobs (default: the number of cores)
# The run starts from the seeds in tests/fuzz/corpus/TARGET (plus tests/fuzz/regressions/TARGET),
# grows its working corpus in $RTGS_BUILD_DIR/corpus/TARGET and writes crashing inputs to
# $RTGS_BUILD_DIR/crashes/TARGET/. Keep a fixed crash as a regression: copy it to
# tests/fuzz/regressions/TARGET/ (the unit test 'fuzz inputs: ...' replays those files).
# Extra arguments go to libFuzzer (default: one fuzzing process; e.g. -jobs=2 -workers=2 for two,
# whose output then goes to fuzz-N.log files in $RTGS_BUILD_DIR).
# Exit status: 0 no crash, 1 a crash was found (or the build failed), 2 bad usage.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"

usage() { echo "usage: scripts/fuzz.sh ply|config|tum|replica|cli SECONDS [libFuzzer options...]" >&2; exit 2; }
[ "$#" -ge 2 ] || usage
target="${1#fuzz_}"; seconds="$2"; shift 2
case "$target" in ply|config|tum|replica|cli) ;; *) echo "scripts/fuzz.sh: unknown target '$target'" >&2; usage ;; esac
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -ge 1 ] || { echo "scripts/fuzz.sh: SECONDS must be a positive integer, got '$seconds'" >&2; usage; }

ensure_packages clang libclang-rt-dev
ensure_systemc   # the project's configure step looks for SystemC even though the fuzz targets do not use it
dir="$(realpath -m "${RTGS_BUILD_DIR:-$RTGS_BUILD/fuzz}")"  # absolute: the script changes folder
if [ ! -f "$dir/CMakeCache.txt" ] || [ "$RTGS_ROOT/CMakeLists.txt" -nt "$dir/CMakeCache.txt" ]; then
  cmake -S "$RTGS_ROOT" -B "$dir" -DCMAKE_PREFIX_PATH="$SYSTEMC_PREFIX" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DRTGS_FUZZ=ON -DRTGS_BUILD_TESTS=OFF \
    -DRTGS_BUILD_BENCH=OFF >/dev/null || die "CMake configure failed (run: cmake -S $RTGS_ROOT -B $dir ... to see why)"
fi
cmake --build "$dir" --target "fuzz_$target" -j "$RTGS_JOBS" || die "build of fuzz_$target failed in $dir"

src="$RTGS_ROOT/tests/fuzz"
corpus="$dir/corpus/$target"; crashes="$dir/crashes/$target"
mkdir -p "$corpus" "$crashes"
seeds=()
for d in "$src/corpus/$target" "$src/regressions/$target"; do [ -d "$d" ] && seeds+=("$d"); done
opts=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
      -artifact_prefix="$crashes/")
[ -f "$src/$target.dict" ] && opts+=(-dict="$src/$target.dict")
log "fuzzing $target for $seconds s (corpus $corpus, crashes to $crashes/)"
cd "$dir"
set +e
"$dir/tests/fuzz/fuzz_$target" "${opts[@]}" "$@" "$corpus" "${seeds[@]}"
rc=$?
set -e
found=$(find "$crashes" -type f | wc -l)
log "fuzz_$target exited $rc; $found input(s) in $crashes/"
[ "$rc" = 0 ] || exit 1
