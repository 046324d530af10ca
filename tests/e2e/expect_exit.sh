#!/usr/bin/env bash
# expect_exit.sh CODE REGEX CMD...: run CMD, require exit status CODE and stderr+stdout matching REGEX.
want="$1"; regex="$2"; shift 2
out=$("$@" 2>&1); got=$?
if [ "$got" != "$want" ]; then echo "expected exit $want, got $got; output:"; echo "$out"; exit 1; fi
if ! printf '%s' "$out" | grep -Eq -- "$regex"; then echo "output does not match /$regex/:"; echo "$out"; exit 1; fi
echo "ok: exit $got, output matches"
printf '%s\n' "$out" | head -n 3 | sed 's/^/| /'
