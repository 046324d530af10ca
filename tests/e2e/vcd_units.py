#!/usr/bin/env python3
"""vcd_units.py VCD: check that a real accelerator run's VCD shows every unit working.

Every unit instance's busy signal must take both 0 and 1, and its progress counters must rise
(WSU dispatches, GMU merges, PE batches, Merging Tree partials, Pose Unit updates, Gaussian
Sharing Cache hits and misses). Exits 1 naming the first signal that does not."""
import re
import sys


def parse(path):
    names, values, scope = {}, {}, []
    with open(path) as f:
        in_defs = True
        for line in f:
            t = line.split()
            if not t:
                continue
            if in_defs:
                if t[0] == "$scope":
                    scope.append(t[2])
                elif t[0] == "$upscope":
                    scope.pop()
                elif t[0] == "$var":
                    names[t[3]] = ".".join(scope[1:] + [t[4]])  # drop the top "SystemC" scope
                elif t[0] == "$enddefinitions":
                    in_defs = False
                continue
            if t[0].startswith("b") and len(t) == 2:
                values.setdefault(t[1], []).append(int(t[0][1:], 2))
            elif len(t) == 1 and t[0][:1] in "01" and len(t[0]) > 1:  # a 1-bit value: 0id / 1id
                values.setdefault(t[0][1:], []).append(int(t[0][0]))
    by_name = {}
    for ident, name in names.items():
        by_name[name] = values.get(ident, [])
    return by_name


def main():
    sig = parse(sys.argv[1])
    units = sorted({m.group(1) for n in sig for m in [re.match(r"units\.([a-z]+[0-9]*)\.", n)] if m})
    if not units:
        print("no unit signals in the VCD")
        return 1
    busy = [n for n in sig if n.endswith(".busy") and n.startswith("units.")]
    for n in busy:
        vals = set(sig[n])
        if not ({0, 1} <= vals):
            print(f"{n} never toggles (values {sorted(vals)})")
            return 1
    rising = [n for n in sig if re.match(r"units\.(wsu\d+\.dispatched|gmu\d+\.merges|pe\d+\.batches|tree\.partials|"
                                       r"pose\.updates|gsc\.hits|gsc\.misses)$", n)]
    for n in rising:
        v = sig[n]
        if len(v) < 2 or v[-1] <= v[0]:
            print(f"{n} does not rise ({v[:3]}...{v[-3:]})")
            return 1
    q = sig.get("units.gsc.queue")
    if q is None or max(q) < 1:
        print("units.gsc.queue missing or never above 0 (the GSC's request queue)")
        return 1
    # FIFO levels between hand-offs (--vcd-fifo-peaks, argument "peaks"): each queue shows a
    # token at some time and empties again.
    queues = [n for n in sig if n.startswith("units.") and re.search(r"(^|[._])queue$", n) and n != "units.gsc.queue"]
    if "peaks" not in sys.argv[2:]:
        queues = []
    for n in queues:
        v = sig[n]
        if not v or max(v) < 1 or v[-1] != 0 and 0 not in v[1:]:
            print(f"{n}: the FIFO level never shows a hand-off (values {sorted(set(v))[:5]})")
            return 1
    # Software: the driver's calls and the SMs' kernels, each starting and ending.
    calls = set(sig.get("host.driver_call", []))
    if not ({0, 1} <= calls and (2 in calls or 3 in calls)):
        print(f"host.driver_call does not show RTGS_execute and RTGS_check_status (values {sorted(calls)})")
        return 1
    kern = set(sig.get("sm.kernel", []))
    if 0 not in kern or len(kern - {0}) < 2:
        print(f"sm.kernel does not show the SMs' kernels (values {sorted(kern)})")
        return 1
    kinds = {re.sub(r"\d+$", "", u) for u in units}
    for k in ("re", "wsu", "gmu", "stage", "pe", "tree", "pose", "gsc"):
        if k not in kinds:
            print(f"no signals of unit kind {k}")
            return 1
    print(f"ok: {len(busy)} busy signals toggle, {len(rising)} counters rise, {len(queues)} FIFO levels show hand-offs, "
          f"{len(kern) - 1} SM kernels and {len(calls) - 1} driver calls seen, units {len(units)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
