#!/usr/bin/env bash
# boundary_check.sh SRC: the host software (host/: driver, SLAM application and its platform
# backend) reaches the RTGS device only through the driver, the registers and the modelled
# memory. It must not include a header of the RTGS units (modules/) or of the SoC top level,
# and no host library may link a unit library (rtgs_mod_*).
set -eu
src="$1"
bad=$(grep -rnE '#[[:space:]]*include[[:space:]]*[<"]rtgs/(modules|soc)/' "$src/host" || true)
if [ -n "$bad" ]; then
  echo "host software includes RTGS unit / SoC headers:"; echo "$bad"; exit 1
fi
bad=$(grep -rn 'rtgs_mod_\|rtgs_soc' --include=CMakeLists.txt "$src/host" | grep -v ':[0-9]*:[[:space:]]*#' || true)
if [ -n "$bad" ]; then
  echo "a host library links an RTGS unit / SoC library:"; echo "$bad"; exit 1
fi
# The backend really is the one in host/ (a moved file would make the check vacuous).
[ -f "$src/host/slam_platform/src/platform_backend.cpp" ] || { echo "platform backend not under host/"; exit 1; }
n=$(find "$src/host" -name '*.c' -o -name '*.cpp' -o -name '*.h' -o -name '*.hpp' | wc -l)
echo "ok: $n host sources, no modules/ or soc/ include, no unit library linked"
