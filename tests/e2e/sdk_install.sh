#!/usr/bin/env bash
# sdk_install.sh SRC BUILD OUT: the SDK as a user gets it. Installs the build into a temporary
# prefix, builds examples/driver with CMake (find_package(rtgs-vp)) against the install tree and
# runs its frame; builds the same program and the C99 probe with pkg-config; checks that the
# installed package names no path inside the source or build tree.
set -eu
src="$1"; build="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
prefix="$out/prefix"
cmake --install "$build" --prefix "$prefix" > "$out/install.log"
for f in include/rtgs/rtgs_regs.h include/rtgs/rtgs_blocks.h include/rtgs/driver/rtgs_driver.h \
         lib/cmake/rtgs-vp/rtgs-vp-config.cmake lib/pkgconfig/rtgs-vp.pc lib/pkgconfig/rtgs-vp-driver.pc bin/rtgs-vp; do
  test -e "$prefix/$f" || { echo "not installed: $f"; exit 1; }
done
if grep -rlF -e "$src/" -e "$build/" "$prefix/lib/cmake" "$prefix/lib/pkgconfig"; then
  echo "the installed package refers to the source or build tree (above)"; exit 1
fi
"$prefix/bin/rtgs-vp" --version | grep -q "^rtgs-vp " || { echo "the installed rtgs-vp does not run"; exit 1; }
# CMake: the example's own project against the install tree only.
cmake -S "$src/examples/driver" -B "$out/cmake" -DCMAKE_PREFIX_PATH="$prefix" > "$out/configure.log"
cmake --build "$out/cmake" > "$out/build.log" 2>&1 || { cat "$out/build.log"; exit 1; }
"$out/cmake/render_frame" "$out/frame.ppm" | tee "$out/cmake.txt"
grep -q "max |units - golden| = 0$" "$out/cmake.txt"
test -s "$out/frame.ppm"
# pkg-config: the same program, and the C99 probe against the driver alone.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
# shellcheck disable=SC2046
${CXX:-c++} -O1 -o "$out/render_frame_pc" "$src/examples/driver/render_frame.cpp" $(pkg-config --cflags --libs rtgs-vp)
"$out/render_frame_pc" | tee "$out/pc.txt"
cmp <(sed 's/, [0-9.]* us simulated//' "$out/cmake.txt") <(sed 's/, [0-9.]* us simulated//' "$out/pc.txt")
# shellcheck disable=SC2046
${CC:-cc} -std=c99 -Wall -Wextra -pedantic -Werror -o "$out/probe" "$src/examples/driver-c/probe.c" $(pkg-config --cflags --libs rtgs-vp-driver)
"$out/probe" | tee "$out/probe.txt"
grep -q "driver not initialised" "$out/probe.txt"
# The driver as its own process: examples/client against the install tree; the installed
# rtgs-vp serves the client, and the same application in-process prints the same lines.
cmake -S "$src/examples/client" -B "$out/client" -DCMAKE_PREFIX_PATH="$prefix" > "$out/client-configure.log"
cmake --build "$out/client" > "$out/client-build.log" 2>&1 || { cat "$out/client-build.log"; exit 1; }
"$out/client/demo_inprocess" --frames 2 > "$out/inprocess.txt"
rm -f "$out/s.sock"
"$prefix/bin/rtgs-vp" serve --socket "$out/s.sock" --clients 1 > "$out/serve.txt" 2>&1 &
srv=$!
for _ in $(seq 100); do [ -S "$out/s.sock" ] && break; sleep 0.05; done
"$out/client/demo_client" "$out/s.sock" --frames 2 > "$out/client.txt" || { kill $srv; exit 1; }
wait $srv
cmp "$out/inprocess.txt" "$out/client.txt" || { echo "serve and in-process differ"; exit 1; }
cat "$out/client.txt"
# A firmware plug-in built outside the project (examples/firmware), loaded by the installed rtgs-vp.
cmake -S "$src/examples/firmware" -B "$out/fw" -DCMAKE_PREFIX_PATH="$prefix" > "$out/fw-configure.log"
cmake --build "$out/fw" > "$out/fw-build.log" 2>&1 || { cat "$out/fw-build.log"; exit 1; }
rm -f "$out/s.sock"
"$prefix/bin/rtgs-vp" serve --socket "$out/s.sock" --clients 1 --firmware "$out/fw/libown_loop.so" > "$out/serve-fw.txt" 2>&1 &
srv=$!
for _ in $(seq 100); do [ -S "$out/s.sock" ] && break; sleep 0.05; done
"$out/client/demo_client" "$out/s.sock" --frames 2 > "$out/client-fw.txt" || { kill $srv; cat "$out/serve-fw.txt"; exit 1; }
wait $srv
grep -q "firmware plug-in 'own_loop'" "$out/serve-fw.txt" || { echo "the plug-in was not used"; exit 1; }
cmp <(grep '^frame' "$out/inprocess.txt") <(grep '^frame' "$out/client-fw.txt") || { echo "own_loop's frames differ"; exit 1; }
echo "ok: installed SDK builds and runs the examples (CMake and pkg-config)"
