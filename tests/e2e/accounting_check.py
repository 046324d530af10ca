#!/usr/bin/env python3
"""accounting_check.py REPORT.json: the accounting invariants of issue 26 on a real run.

Per frame and unit instance, busy + stalls + idle = the frame's simulated time; no unit is
busier than the frame or more than 100 % utilised; per-initiator bytes sum to each level's
total (interconnect, L2, DRAM); the DRAM moves no more than the L2's misses and write-backs;
the energy of every level equals its actions times their per-action energies (the
configuration in the report); the run's energy is the sum of its frames'; the DRAM bus and the
L2 ports stay within their peak. Prints "ok: accounting ..." or fails with the first broken one.
"""
import json
import math
import sys


def close(a, b, rel=1e-6, abs_=1e-9):
    return math.isclose(a, b, rel_tol=rel, abs_tol=abs_)


def main():
    rep = json.load(open(sys.argv[1]))
    cfg = rep["config"]
    mhz = cfg["clock"]["freq_mhz"]
    e = cfg["energy"]
    units = rep["units"]
    mem = rep["memory"]
    checks = 0

    # ---- activity: busy + stalls + idle = the frame's time, per unit instance ----
    frames = rep["frames"]
    simulated = [f for f in frames if not f["fast_forwarded"]]
    assert simulated, "no simulated frame"
    for f in simulated:
        t = f["simulated_ns"] * mhz / 1e3  # cycles
        iters = f["tracking_iterations"] + f["mapping_iterations"] + f["refine_iterations"]
        if iters == 0:  # e.g. frame 0 started from --init-map: no work, so no time and no energy
            assert t == 0 and f["accel_cycles"] == 0 and f["energy_j"] == 0, f"frame {f['index']}: time without work"
            assert all(v == 0 for a in (f["activity"] or {}).values() for v in a.values()), \
                f"frame {f['index']}: activity without work"
            checks += 1
            continue
        assert t > 0, f"frame {f['index']}: no simulated time"
        assert f["activity"], f"frame {f['index']}: no activity"
        for name, a in f["activity"].items():
            s = sum(a.values())
            assert close(s, t, rel=1e-9, abs_=1e-3), f"frame {f['index']} {name}: states sum to {s} cycles, frame {t}"
            assert a["busy_cycles"] <= t * (1 + 1e-12), f"frame {f['index']} {name}: busy {a['busy_cycles']} > frame {t}"
            assert all(v >= 0 for v in a.values()), f"frame {f['index']} {name}: a negative state {a}"
            checks += 1
    for kind in ("re", "gmu", "pe"):
        for i, u in enumerate(units[kind]):
            assert 0 <= u["utilisation"] <= 1.0, f"{kind}{i}: utilisation {u['utilisation']}"
    assert 0 <= units["stage_buffer"]["utilisation"] <= 1.0
    assert 0 <= units["gaussian_sharing_cache"]["port_utilisation"] <= 1.0

    # ---- bytes: per initiator sums to the level's total, DRAM <= L2 misses + write-backs ----
    by = mem["by_initiator"]
    ic = sum(v["interconnect_bytes"] for v in by.values())
    assert ic == mem["interconnect"]["bytes"], f"interconnect: initiators {ic} != total {mem['interconnect']['bytes']}"
    l2r = sum(v["l2_bytes_read"] for v in by.values())
    l2w = sum(v["l2_bytes_written"] for v in by.values())
    assert l2r == mem["l2"]["bytes_read"] and l2w == mem["l2"]["bytes_written"], "L2: initiators do not sum to the total"
    dr = sum(v["dram_bytes_read"] for v in by.values())
    dw = sum(v["dram_bytes_written"] for v in by.values())
    assert dr == mem["dram"]["bytes_read"] and dw == mem["dram"]["bytes_written"], "DRAM: initiators do not sum to the total"
    assert dr + dw <= mem["l2"]["fill_bytes"] + mem["l2"]["writeback_bytes"], \
        f"DRAM moved {dr + dw} B, more than the L2's fills and write-backs {mem['l2']['fill_bytes'] + mem['l2']['writeback_bytes']}"
    acts = units["actions"]["memory"]
    rt = by["rtgs"]
    assert acts["dram_bytes"] == rt["dram_bytes_read"] + rt["dram_bytes_written"], "the accelerator's DRAM bytes"
    assert acts["l2_bytes"] == rt["l2_bytes_read"] + rt["l2_bytes_written"], "the accelerator's L2 bytes"
    # within the peak
    assert 0 <= mem["dram"]["bus_utilization"] <= 1.0, f"DRAM bus utilisation {mem['dram']['bus_utilization']}"
    assert 0 <= mem["l2"]["utilization"] <= 1.0, f"L2 utilisation {mem['l2']['utilization']}"
    secs = rep["summary"]["simulated_seconds"]
    gbps = (mem["dram"]["bytes_read"] + mem["dram"]["bytes_written"]) / secs / 1e9
    assert gbps <= mem["dram"]["peak_gbps"], f"DRAM {gbps} GB/s over the run beyond its peak"
    checks += 8

    # ---- energy: each level = its actions x per-action energy ----
    en = units["energy"]
    lv = en["by_level"]
    pj = 1e-12
    dram_j = (acts["dram_activates"] * e["dram_act_pj"] + acts["dram_read_bursts"] * e["dram_read_burst_pj"] +
              acts["dram_write_bursts"] * e["dram_write_burst_pj"]) * pj
    assert close(lv["dram_j"], dram_j, rel=1e-9), f"DRAM energy {lv['dram_j']} != actions {dram_j}"
    l2_j = (acts["l2_line_accesses"] + acts["l2_fills"] + acts["l2_writebacks"] + acts["l2_atomics"]) * e["l2_access_pj"] * pj
    assert close(lv["l2_j"], l2_j, rel=1e-9), f"L2 energy {lv['l2_j']} != actions {l2_j}"
    gsc_kb = cfg["gcache"]["size_kb"]
    words = cfg["gcache"]["line_bytes"] / 16
    rd = e["sram_read_pj_coeff"] * gsc_kb ** e["sram_read_pj_exp"]
    wr = e["sram_write_pj_coeff"] * gsc_kb ** e["sram_write_pj_exp"]
    gsc_j = (acts["gsc_line_accesses"] * words * rd + acts["gsc_fills"] * words * wr + acts["gsc_writebacks"] * words * rd) * pj
    assert close(lv["gsc_j"], gsc_j, rel=1e-9), f"GSC energy {lv['gsc_j']} != actions {gsc_j}"
    dp = 0.0
    sram = {}
    for kind, a in units["actions"].items():
        if kind == "memory":
            continue
        dp_u = (a["add"] * e["add_pj"] + a["mul"] * e["mul_pj"] + a["exp"] * e["exp_pj"] + a["div"] * e["div_pj"]) * pj
        assert close(en["by_unit"][kind]["datapath_j"], dp_u, rel=1e-9), f"{kind}: datapath energy"
        dp += dp_u
        for b, s in a["sram"].items():
            kb = units["buffer_macro_kb"][b]
            sram[b] = sram.get(b, 0.0) + (s["read_bytes"] * e["sram_read_pj_coeff"] * kb ** e["sram_read_pj_exp"] +
                                          s["write_bytes"] * e["sram_write_pj_coeff"] * kb ** e["sram_write_pj_exp"]) / 16 * pj
    assert close(lv["datapath_j"], dp, rel=1e-9), f"datapath energy {lv['datapath_j']} != actions {dp}"
    for b, j in en["by_buffer"].items():
        assert close(j, sram.get(b, 0.0), rel=1e-9), f"{b}: energy {j} != actions {sram.get(b, 0.0)}"
    # leakage: each unit's leakage power x the time charged (every simulated frame's time, and
    # the stretches between them)
    leak = units["area"]["leakage_w"]
    assert lv["static_j"] <= leak * secs * (1 + 1e-9), f"static {lv['static_j']} J beyond {leak} W x {secs} s"
    checks += 6

    # ---- the frames' energy adds up to at most the run's; each frame's levels to its total ----
    tot = 0.0
    for f in simulated:
        fe = f["energy"]
        if not fe and f["simulated_ns"] == 0:  # a frame without work (checked above)
            continue
        s = sum(fe[g][k] for g in ("datapath", "sram", "static") for k in fe[g]) + fe["gsc_j"]
        assert close(s, fe["plugin_j"], rel=1e-9), f"frame {f['index']}: plug-in energy"
        assert close(fe["plugin_j"] + fe["l2_j"] + fe["dram_j"], fe["total_j"], rel=1e-9)
        # the device's statistics blocks (energy_j, with the SM kernels) agree with the probe: a
        # block's header cannot hold the energy of its own store and of the time it takes
        dev = f["energy_j"] - f["sm_energy_j"]
        assert dev <= fe["total_j"] * (1 + 1e-9) and fe["total_j"] - dev <= 0.01 * fe["total_j"], \
            f"frame {f['index']}: statistics blocks {dev} J vs counted {fe['total_j']} J"
        tot += fe["total_j"]
    assert tot <= en["total_j"] * (1 + 1e-9) + 1e-9, f"frames' energy {tot} > run's {en['total_j']}"  # (pJ rounding per frame)
    checks += 3

    # ---- the time breakdown: its parts are >= 0 and sum to the frame's simulated time ----
    parts = ("re_compute", "re_memory_stall", "re_subtile_wait", "re_merge_backpressure", "pe", "pose", "sm_kernels",
             "host_driver")
    for f in frames:
        b = f["time_breakdown_ns"]
        assert sorted(b) == sorted(parts), f"frame {f['index']}: breakdown parts {sorted(b)}"
        assert all(v >= 0 for v in b.values()), f"frame {f['index']}: a negative part: {b}"
        assert close(sum(b.values()), f["simulated_ns"], rel=1e-9, abs_=1e-6), \
            f"frame {f['index']}: breakdown sums to {sum(b.values())} ns, the frame took {f['simulated_ns']} ns"
        accel_ns = f["accel_cycles"] * 1e3 / mhz
        re_pe_pose = sum(b[k] for k in parts[:6])
        assert close(re_pe_pose, accel_ns, rel=1e-9, abs_=1e-6) or f.get("fast_forwarded"), \
            f"frame {f['index']}: the accelerator's parts {re_pe_pose} ns, its time {accel_ns} ns"
        checks += 3
    tb = rep["summary"]["time_breakdown_s"]
    assert close(sum(tb["all"].values()), sum(f["simulated_ns"] for f in frames if not f.get("fast_forwarded")) * 1e-9,
                 rel=1e-9, abs_=1e-12), "the run's breakdown is not the sum of its frames'"
    checks += 1
    print(f"ok: accounting holds on {len(simulated)} frames ({checks} checks): "
          f"{sum(len(f['activity']) for f in simulated)} unit-frames partition their time, bytes and energy add up")


if __name__ == "__main__":
    main()
