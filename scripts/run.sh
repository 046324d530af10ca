#!/usr/bin/env bash
# scripts/run.sh [rtgs-vp arguments...]
# Installs what is missing (Debian packages; SystemC built from Accellera's source), builds
# rtgs-vp (Release) and runs it. With no arguments it runs the SLAM on the built-in scene
# (30 frames, 160x120) on the platform; any arguments are passed to rtgs-vp
# (e.g. scripts/run.sh --version, scripts/run.sh run --dataset DIR).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"

ensure_packages
ensure_systemc
build_project release -DCMAKE_BUILD_TYPE=Release -DRTGS_BUILD_TESTS=OFF >&2
VP="$RTGS_BUILD_DIR/bin/rtgs-vp"
export SC_COPYRIGHT_MESSAGE=DISABLE

if [ "$#" -eq 0 ]; then
  # Embedded default: the SLAM run on the built-in scene, on the modelled RTGS units.
  "$VP" --version
  exec "$VP" run
fi
exec "$VP" "$@"
