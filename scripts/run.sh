#!/usr/bin/env bash
# scripts/run.sh [rtgs-vp arguments...]
# Installs what is missing (Debian packages; SystemC built from Accellera's source), builds
# rtgs-vp (Release) and runs it. With no arguments it runs the platform on its embedded
# default; any arguments are passed to rtgs-vp (e.g. scripts/run.sh --version).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"

ensure_packages
ensure_systemc
build_project release -DCMAKE_BUILD_TYPE=Release -DRTGS_BUILD_TESTS=OFF >&2
VP="$RTGS_BUILD_DIR/bin/rtgs-vp"
export SC_COPYRIGHT_MESSAGE=DISABLE

if [ "$#" -eq 0 ]; then
  # Embedded default: until the SLAM run lands, the platform's self-check.
  "$VP" --version
  exec "$VP" smoke
fi
exec "$VP" "$@"
