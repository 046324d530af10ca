#!/usr/bin/env bash
# scripts/test.sh [--sanitize] [--all] [ctest arguments...]
# Installs what is missing, builds the project and runs the test suite through CTest.
# Default: every label except `slow`. --all includes slow tests. --sanitize builds with
# AddressSanitizer + UndefinedBehaviorSanitizer in build/sanitize. Exits non-zero on failure.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"

variant=default
flags=(-DCMAKE_BUILD_TYPE=Release)
select=(-LE slow)
extra=()
for a in "$@"; do
  case "$a" in
    --sanitize) variant=sanitize; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DRTGS_SANITIZE=ON) ;;
    --all) select=() ;;
    *) extra+=("$a") ;;
  esac
done

ensure_packages chromium parallel valgrind  # the browser test of report.html, the sweep test, the serve client under valgrind
if [ "${#select[@]}" -eq 0 ]; then ensure_packages slurm-wlm munge; fi  # --all: the Slurm sweep test (slow)
ensure_systemc
build_project "$variant" "${flags[@]}"
export SC_COPYRIGHT_MESSAGE=DISABLE
if [ "$variant" = sanitize ]; then
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
cd "$RTGS_BUILD_DIR"
exec ctest --output-on-failure -j "$RTGS_JOBS" "${select[@]}" "${extra[@]}"
