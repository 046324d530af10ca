#!/usr/bin/env python3
"""timeline_check.py FILE [--frames N]: a `run --timeline` file is Chrome trace-event JSON that
Perfetto and chrome://tracing open: known phases with their fields, timestamps that never go
back on a track (per thread for slices, per counter series), a track per unit instance with
slices on every one, the SM kernels and the host driver, the three flags as instant events and
the FIFO / buffer / DRAM counters. --frames A,B,..: the host's frame track holds exactly these frames."""
import json
import sys
from collections import defaultdict

path = sys.argv[1]
want_frames = (sorted(int(x) for x in sys.argv[sys.argv.index("--frames") + 1].split(","))
               if "--frames" in sys.argv else None)
doc = json.load(open(path))
assert isinstance(doc, dict) and isinstance(doc.get("traceEvents"), list), "no traceEvents list"
ev = doc["traceEvents"]
procs, threads = {}, {}
slices, last_ts, last_counter, last_value = defaultdict(int), {}, {}, {}
instants, counters = defaultdict(int), set()
for e in ev:
    ph = e.get("ph")
    assert ph in ("M", "X", "C", "i"), f"unknown phase {ph}: {e}"
    assert isinstance(e.get("pid"), int) and isinstance(e.get("tid"), int), f"pid/tid missing: {e}"
    assert isinstance(e.get("name"), str) and e["name"], f"name missing: {e}"
    if ph == "M":
        if e["name"] == "process_name":
            procs[e["pid"]] = e["args"]["name"]
        elif e["name"] == "thread_name":
            threads[(e["pid"], e["tid"])] = e["args"]["name"]
        continue
    ts = e.get("ts")
    assert isinstance(ts, (int, float)) and ts >= 0, f"bad ts: {e}"
    if ph == "X":
        assert isinstance(e.get("dur"), (int, float)) and e["dur"] > 0, f"bad dur (a zero-length slice): {e}"
        key = (e["pid"], e["tid"])
        assert ts >= last_ts.get(key, 0), f"slice timestamps go back on track {key}: {e}"
        last_ts[key] = ts
        slices[key] += 1
    elif ph == "C":
        assert isinstance(e.get("args", {}).get("value"), (int, float)), f"counter without a value: {e}"
        key = (e["pid"], e["name"])
        assert ts >= last_counter.get(key, 0), f"counter {key} goes back: {e}"
        last_counter[key] = ts
        assert last_value.get((e["pid"], e["tid"], e["name"])) != e["args"]["value"], f"counter repeats its value: {e}"
        last_value[(e["pid"], e["tid"], e["name"])] = e["args"]["value"]
        counters.add(e["name"])
    else:
        assert e.get("s") in ("g", "p", "t"), f"instant without scope: {e}"
        instants[e["name"]] += 1
        if e.get("s") == "t":  # a unit's zero-duration slice is an instant on its track
            slices[(e["pid"], e["tid"])] += 1
names = {k: f"{procs.get(k[0], '?')} / {v}" for k, v in threads.items()}
unit_tracks = [k for k, n in names.items() if n.startswith("RTGS accelerator /") and not n.endswith("FIFO levels")]
empty = [names[k] for k in unit_tracks if slices[k] == 0]
assert not empty, f"unit tracks without slices: {empty}"
labels = {names[k].split(" / ", 1)[1] for k in unit_tracks}
for need in ["controller (protocol)", "WSU 0", "WSU 15", "RE 0", "RE 15", "GMU 0", "GMU 3", "stage buffer", "PE 0", "PE 15",
             "merging tree", "pose unit"]:
    assert need in labels, f"no track '{need}' (have {sorted(labels)})"
for need in ("SM cluster (firmware) / kernels", "host CPU / driver"):
    assert any(n == need and slices[k] > 0 for k, n in names.items()), f"no slices on '{need}'"
for flag in ("Input_done", "gradient_ready", "pruning_done"):
    assert instants[flag] > 0, f"no '{flag}' instant event"
assert "DRAM bandwidth (GB/s)" in counters and "stage buffer occupancy (entries)" in counters, sorted(counters)
assert any(c.endswith("stage_queue") for c in counters), f"no FIFO level counter: {sorted(counters)}"
# The sequence's frames: slices on the host's "SLAM frames" track, id = the dataset frame index.
frame_track = [k for k, n in names.items() if n == "host CPU / SLAM frames"]
assert frame_track, "no 'host CPU / SLAM frames' track"
frames = sorted(e["args"]["id"] for e in ev if e.get("ph") == "X" and (e["pid"], e["tid"]) == frame_track[0])
if want_frames is not None:
    assert frames == want_frames, f"frames {frames} on the host track, expected {want_frames}"
print(f"ok: timeline of {len(ev)} events, {len(unit_tracks)} unit tracks with slices, {len(frames)} frames, "
      f"{sum(instants.values())} flag events, {len(counters)} counter series")
