#!/usr/bin/env bash
# serve_firmware.sh VP CLIENT PLUGINDIR OUT: firmware plug-ins under `serve`. examples/firmware's
# own_loop gives the built-in firmware's images and unit cycles; a plug-in that never writes
# Input_done fails the frame and the message names it; bad plug-ins are refused at start.
set -u
vp="$1"; client="$2"; dir="$3"; out="$4"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
serve_one() {  # serve_one NAME FIRMWARE_ARGS...: one client's demo run; its stdout/stderr in $out/NAME.*
  local name="$1"; shift
  rm -f "$out/s.sock"
  "$vp" --set sim.flag_timeout_us=200 serve --socket "$out/s.sock" --clients 1 "$@" > "$out/$name.serve" 2>&1 &
  local srv=$!
  for _ in $(seq 200); do [ -S "$out/s.sock" ] && break; sleep 0.02; done
  [ -S "$out/s.sock" ] || { cat "$out/$name.serve"; fail "$name: the server did not start"; }
  "$client" "$out/s.sock" --frames 2 > "$out/$name.out" 2> "$out/$name.err"
  echo $? > "$out/$name.rc"
  wait $srv || fail "$name: serve exited with $?"
}
serve_one builtin
serve_one own_loop --firmware "$dir/libown_loop.so"
[ "$(cat "$out/builtin.rc")" = 0 ] || fail "built-in firmware: $(cat "$out/builtin.err")"
[ "$(cat "$out/own_loop.rc")" = 0 ] || fail "own_loop: $(cat "$out/own_loop.err")"
grep -q "firmware plug-in 'own_loop'" "$out/own_loop.serve" || fail "serve does not say which firmware it runs"
# images and the units' cycles are the built-in firmware's (the host's time is not: own work)
cmp <(grep '^frame' "$out/builtin.out") <(grep '^frame' "$out/own_loop.out") || fail "own_loop's frames differ from the built-in's"
echo "ok: own_loop plug-in = built-in firmware ($(grep -c '^frame' "$out/own_loop.out") frames)"
serve_one lazy --firmware "$dir/liblazy.so"
[ "$(cat "$out/lazy.rc")" != 0 ] || fail "the lazy plug-in's frame did not fail"
grep -q "firmware plug-in 'lazy' .* never wrote Input_done for frame 0 iteration 0" "$out/lazy.err" ||
  fail "the failure does not name the plug-in: $(cat "$out/lazy.err")"
grep -q "the SMs: firmware plug-in 'lazy'" "$out/lazy.serve" || fail "serve's log does not name the plug-in"
echo "ok: $(grep -o "firmware plug-in 'lazy'.*" "$out/lazy.err" | head -1)"
expect2() {  # expect2 REGEX ARGS...: serve refuses to start, exit 2, message matching REGEX
  local regex="$1"; shift
  "$vp" serve --socket "$out/never.sock" "$@" > "$out/bad.txt" 2>&1; local rc=$?
  [ $rc = 2 ] || fail "expected exit 2, got $rc: $(cat "$out/bad.txt")"
  grep -Eq -- "$regex" "$out/bad.txt" || fail "message does not match /$regex/: $(cat "$out/bad.txt")"
  [ ! -e "$out/never.sock" ] || fail "a refused server left a socket behind"
  echo "ok: $(cat "$out/bad.txt")"
}
expect2 "built for firmware ABI version 99; this rtgs-vp speaks version 1" --firmware "$dir/libwrong_abi.so"
expect2 "not a firmware plug-in \(it exports no rtgs_firmware_plugin" --firmware "$(dirname "$vp")/../lib/librtgs_imgcodecs.so"
expect2 "cannot load it: .*no-such-plugin.so" --firmware "$dir/no-such-plugin.so"
echo "plain text" > "$out/not-elf.so"
expect2 "cannot load it: .*not-elf.so" --firmware "$out/not-elf.so"
echo "ok: firmware plug-ins"
