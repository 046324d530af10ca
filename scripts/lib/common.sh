#!/usr/bin/env bash
# Shared helpers for scripts/run.sh and scripts/test.sh: install what is missing,
# build SystemC from Accellera's source (via Debian's source archive), configure and build.
# Sourced, not executed.

set -euo pipefail

RTGS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
RTGS_BUILD="${RTGS_BUILD:-$RTGS_ROOT/build}"
RTGS_JOBS="${RTGS_JOBS:-$(nproc 2>/dev/null || echo 2)}"

# Debian packages the project builds against (OpenCV: only the modules used).
RTGS_PACKAGES=(
  build-essential cmake pkg-config xz-utils
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
  catch2 libspdlog-dev libfmt-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libbenchmark-dev gtkwave python3 python3-matplotlib zlib1g-dev
  libjs-chart.js
)

log() { printf '[rtgs-vp setup] %s\n' "$*" >&2; }
die() { printf '[rtgs-vp setup] error: %s\n' "$*" >&2; exit 1; }

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    die "need root to run: $* (install the packages by hand or run as root)"; fi
}

_apt_updated=0
apt_update_once() {
  if [ "$_apt_updated" = 0 ]; then
    log "apt-get update"
    as_root apt-get update -qq >/dev/null || die "apt-get update failed"
    _apt_updated=1
  fi
}

# Install the Debian packages that are not yet installed; no apt-get at all when all are.
ensure_packages() {
  local missing=() p
  for p in "${RTGS_PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if [ "${#missing[@]}" -eq 0 ]; then return 0; fi
  command -v apt-get >/dev/null || die "missing packages ${missing[*]} and no apt-get on this machine"
  apt_update_once
  log "installing: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null || die "apt-get install failed for: ${missing[*]}"
}

# Enable deb-src entries derived from the machine's own deb822 source file (same URIs and
# Signed-By), for the stable suite and the next one. No host name is written by this script.
enable_deb_src() {
  local out=/etc/apt/sources.list.d/rtgs-vp-deb-src.sources
  [ -f "$out" ] && return 0
  local src=""
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    if grep -qE '^Suites:.*\b(bookworm|trixie)\b' "$f" && ! grep -qE '^Types:.*deb-src' "$f"; then src="$f"; break; fi
  done
  [ -n "$src" ] || die "no deb822 Debian source file found under /etc/apt/sources.list.d to derive deb-src entries from"
  # First stanza whose Suites line names the stable suite without '-security'.
  local uris signed
  uris=$(awk 'BEGIN{RS="";FS="\n"} /Suites:[^\n]*bookworm( |$|\n| bookworm-updates)/ && !/security/ {for(i=1;i<=NF;i++) if($i ~ /^URIs:/){print $i; exit}}' "$src")
  signed=$(awk 'BEGIN{RS="";FS="\n"} /Suites:[^\n]*bookworm/ && !/security/ {for(i=1;i<=NF;i++) if($i ~ /^Signed-By:/){print $i; exit}}' "$src")
  [ -n "$uris" ] || die "could not read a URIs: line from $src"
  log "enabling Debian source packages (derived from $src)"
  { echo "Types: deb-src"; echo "$uris"; echo "Suites: bookworm trixie"; echo "Components: main";
    [ -n "$signed" ] && echo "$signed"; } | as_root tee "$out" >/dev/null
  _apt_updated=0
}

# Obtain Accellera's SystemC release tarball from Debian's source archive.
# Prefers 3.0.1 (trixie; its .dsc is missing so apt exits non-zero but the .orig tarball
# arrives), falls back to 2.3.4 (bookworm). Prints the tarball path.
fetch_systemc_tarball() {
  local dl="$1"; mkdir -p "$dl"
  local t
  for t in "$dl"/systemc_3.0.1.orig.tar.* "$dl"/systemc_2.3.4.orig.tar.*; do
    [ -f "$t" ] && { echo "$t"; return 0; }
  done
  enable_deb_src
  apt_update_once
  ( cd "$dl" && apt-get source --download-only systemc=3.0.1-1 >/dev/null 2>&1 ) || true
  for t in "$dl"/systemc_3.0.1.orig.tar.*; do [ -f "$t" ] && { echo "$t"; return 0; }; done
  log "SystemC 3.0.1 tarball not available; falling back to 2.3.4"
  ( cd "$dl" && apt-get source --download-only systemc=2.3.4-2 >/dev/null 2>&1 ) || true
  for t in "$dl"/systemc_2.3.4.orig.tar.*; do [ -f "$t" ] && { echo "$t"; return 0; }; done
  die "could not obtain Accellera's SystemC source through the Debian source archive (tried 3.0.1-1 and 2.3.4-2)"
}

# Sets SYSTEMC_PREFIX: a user-provided install (SYSTEMC_HOME or a prefix holding
# lib*/cmake/SystemCLanguage), or the cached build inside the build tree.
ensure_systemc() {
  local cand
  local pp="${CMAKE_PREFIX_PATH:-}"
  for cand in "${SYSTEMC_HOME:-}" ${pp//:/ }; do
    [ -n "$cand" ] || continue
    if ls "$cand"/lib*/cmake/SystemCLanguage/SystemCLanguageConfig.cmake >/dev/null 2>&1; then
      SYSTEMC_PREFIX="$cand"; log "using existing SystemC at $cand"; return 0
    fi
  done
  [ -z "${SYSTEMC_HOME:-}" ] || die "SYSTEMC_HOME=$SYSTEMC_HOME has no lib*/cmake/SystemCLanguage/SystemCLanguageConfig.cmake (build SystemC with CMake, or unset SYSTEMC_HOME)"
  local base="$RTGS_BUILD/_deps/systemc"
  SYSTEMC_PREFIX="$base/install"
  if [ -f "$SYSTEMC_PREFIX/.rtgs-complete" ]; then return 0; fi
  local tarball; tarball=$(fetch_systemc_tarball "$base/download")
  log "building SystemC from $(basename "$tarball") (C++17, shared, no examples)"
  rm -rf "$base/src" "$base/build" "$SYSTEMC_PREFIX"; mkdir -p "$base/src"
  tar -xf "$tarball" -C "$base/src" --strip-components=1 || die "cannot unpack $tarball"
  cmake -S "$base/src" -B "$base/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD=17 \
    -DBUILD_SHARED_LIBS=ON -DENABLE_EXAMPLES=OFF -DDISABLE_COPYRIGHT_MESSAGE=ON \
    -DCMAKE_INSTALL_PREFIX="$SYSTEMC_PREFIX" -DCMAKE_INSTALL_LIBDIR=lib >"$base/configure.log" 2>&1 \
    || die "SystemC configure failed, see $base/configure.log"
  cmake --build "$base/build" -j "$RTGS_JOBS" >"$base/build.log" 2>&1 || die "SystemC build failed, see $base/build.log"
  cmake --install "$base/build" >"$base/install.log" 2>&1 || die "SystemC install failed, see $base/install.log"
  touch "$SYSTEMC_PREFIX/.rtgs-complete"
}

# Configure (only when needed) and build the project in $RTGS_BUILD/<variant>.
build_project() {
  local variant="$1"; shift
  local dir="$RTGS_BUILD/$variant"
  if [ ! -f "$dir/CMakeCache.txt" ] || [ "$RTGS_ROOT/CMakeLists.txt" -nt "$dir/CMakeCache.txt" ] || [ -n "${RTGS_RECONFIGURE:-}" ]; then
    cmake -S "$RTGS_ROOT" -B "$dir" -DCMAKE_PREFIX_PATH="$SYSTEMC_PREFIX" "$@" >/dev/null \
      || die "CMake configure failed (run: cmake -S $RTGS_ROOT -B $dir to see why)"
  fi
  cmake --build "$dir" -j "$RTGS_JOBS" || die "build failed in $dir"
  RTGS_BUILD_DIR="$dir"
}

# The benchmarks' binary: SystemC, a Release build without tests in build/release; sets VP and
# enters the repository root (the scripts write bench/results/ and docs/ there).
build_release_vp() {
  ensure_systemc
  build_project release -DCMAKE_BUILD_TYPE=Release -DRTGS_BUILD_TESTS=OFF >&2
  export SC_COPYRIGHT_MESSAGE=DISABLE
  VP="$RTGS_BUILD_DIR/bin/rtgs-vp"
  cd "$RTGS_ROOT"
}
