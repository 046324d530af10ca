#!/usr/bin/env bash
# serve_valgrind.sh VP CLIENT OUT: the driver in its own process runs under valgrind (memcheck:
# no error, no definite leak) against `rtgs-vp serve`, with the same lines as without it.
# Exit 77 (skipped) when valgrind is not installed (scripts/test.sh installs it).
set -u
vp="$1"; client="$2"; out="$3"
command -v valgrind >/dev/null || { echo "valgrind not installed: skipped"; exit 77; }
rm -rf "$out"; mkdir -p "$out"
for mode in plain valgrind; do
  rm -f "$out/s.sock"
  "$vp" serve --socket "$out/s.sock" --clients 1 > "$out/serve-$mode.txt" 2>&1 &
  srv=$!
  for _ in $(seq 200); do [ -S "$out/s.sock" ] && break; sleep 0.02; done
  if [ $mode = valgrind ]; then
    valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite --log-file="$out/valgrind.log" \
      "$client" "$out/s.sock" --frames 2 --irq > "$out/$mode.txt" || { kill $srv; cat "$out/valgrind.log"; echo "FAIL: valgrind"; exit 1; }
  else
    "$client" "$out/s.sock" --frames 2 --irq > "$out/$mode.txt" || { kill $srv; echo "FAIL: client"; exit 1; }
  fi
  wait $srv || { echo "FAIL: serve exited with $?"; exit 1; }
done
cmp "$out/plain.txt" "$out/valgrind.txt" || { echo "FAIL: the client under valgrind printed other lines"; exit 1; }
grep -q "ERROR SUMMARY: 0 errors" "$out/valgrind.log" || { echo "FAIL: valgrind found errors"; exit 1; }
echo "ok: the client under valgrind: $(grep -o 'ERROR SUMMARY: [0-9]* errors' "$out/valgrind.log"), same lines"
