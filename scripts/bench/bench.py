#!/usr/bin/env python3
"""rtgs-vp benchmark driver (scripts/bench.sh calls it after building).

Runs `rtgs-vp run` on the built-in synthetic scene under the configurations of the study,
collects every report.json into bench/results/*.json, draws the plots (matplotlib) and writes
docs/results.md. Every figure in the generated page comes from a run of this script, and the
page lists the command of each run.

  bench.py --vp PATH [--quick] [--results DIR] [--docs FILE] [--plots DIR] [--only GROUPS]

--quick runs every group on tiny inputs (a smoke test of the whole pipeline, < 2 minutes);
its outputs go wherever --results/--docs/--plots point (bench.sh --quick uses a scratch folder).
"""
import argparse
import json
import os
import platform as host_platform
import shlex
import subprocess
import sys
import statistics
import time
from concurrent.futures import ThreadPoolExecutor

PAPER = {
    "ablation": [("RE/PE pipelining", 2.49), ("GMU", 1.87), ("R&B reuse", 1.6), ("WSU + streaming", 1.58),
                 ("adaptive pruning", None), ("dynamic downsampling", 2.60)],
    "imbalance_reduction": 0.3306,
    "merge_reduction": 0.6804,
    "speedup_vs_edge_gpu": 48.8,
    "energy_eff_vs_edge_gpu": 82.5,
    "fps_target": 30.0,
    "onx_monogs_tracking_fps": (0.81, 1.32),
    # MonoGS on the ONX: tracking and mapping "both are configured with 50 iterations per frame"
    # (paper, Sec. 3, Observation 1); Replica frames are 1200x680 (Table 1).
    "onx_iterations_per_frame": 50,
    "dram_utilization": 0.215,
    "l2_utilization": 0.436,
    "l2_bytes": 2 << 20,
    # A published per-pixel depth complexity of trained 3DGS scenes (the issue-18 comparison).
    "depth_complexity_note": (
        "Published figure: trained 3DGS scenes of Mip-NeRF 360 (1M-Gaussian budget) blend on average 34.7 "
        "Gaussians per pixel (49.6 with MCMC densification) — Baranowski et al., \"ConeGS: Error-Guided "
        "Densification Using Pixel Cones for Improved Reconstruction With Fewer Primitives\", 3DV 2026, "
        "arXiv 2511.06810, Table A7 (Gaussians contributing to alpha blending per pixel). The *blended* "
        "column is the comparable one; examined fragments (every tile-list entry a pixel walks until it "
        "terminates) are not reported there."),
}


class Bench:
    def __init__(self, args):
        self.vp = os.path.abspath(args.vp)
        self.quick = args.quick
        self.results = os.path.abspath(args.results)
        self.runs_dir = os.path.join(self.results, "runs")
        self.docs = os.path.abspath(args.docs)
        self.plots = os.path.abspath(args.plots)
        self.data = {}
        self.acc_parts = set(args.accuracy_parts.split(","))
        self.resume = args.resume
        import hashlib
        with open(self.vp, "rb") as f:
            self.vp_sha = hashlib.sha1(f.read()).hexdigest()
        os.makedirs(self.runs_dir, exist_ok=True)
        os.makedirs(self.plots, exist_ok=True)
        os.makedirs(os.path.dirname(self.docs), exist_ok=True)

    # ---- running ------------------------------------------------------------------------
    def run(self, name, args, engine="platform", frames=None, size=None):
        """One `rtgs-vp run`; returns (report, command string). Global options first."""
        out = os.path.join(self.runs_dir, name)
        glob, sub = [], []
        it = iter(args)
        for a in it:  # split global (--set/--hw/--algo) from run options
            if a in ("--set", "--hw", "--algo"):
                glob += [a, next(it)]
            else:
                sub.append(a)
        cmd = [self.vp, "--quiet"] + glob + ["run", "--engine", engine, "--out", out]
        if frames:
            cmd += ["--frames", str(frames)]
        if size:
            cmd += ["--size", size]
        cmd += sub
        # --resume: a run whose folder holds the report of the same command by the same binary is
        # read back instead of run again (long groups survive an interrupted session).
        stamp = os.path.join(out, "bench-command.txt")
        key = self.vp_sha + "\n" + " ".join(cmd) + "\n"
        shown = ["rtgs-vp"] + [c for c in cmd[1:] if c != "--quiet"]
        i = shown.index("--out")
        del shown[i:i + 2]
        if self.resume and os.path.exists(stamp) and os.path.exists(os.path.join(out, "report.json")):
            with open(stamp) as f:
                if f.read() == key:
                    with open(os.path.join(out, "report.json")) as f2:
                        rep = json.load(f2)
                    rep["_bench_steal_s"] = None
                    print(f"  {name}: reused (--resume)", flush=True)
                    return rep, " ".join(shlex.quote(c) for c in shown)
        t0 = time.time()
        steal0 = self.steal_s()
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        steal = None if steal0 is None or self.steal_s() is None else self.steal_s() - steal0
        if p.returncode != 0:
            sys.stderr.write(p.stdout + p.stderr)
            raise SystemExit(f"bench: run '{name}' failed with exit {p.returncode}: {' '.join(cmd)}")
        with open(os.path.join(out, "report.json")) as f:
            rep = json.load(f)
        rep["_bench_steal_s"] = steal
        with open(stamp, "w") as f:
            f.write(key)
        print(f"  {name}: {time.time() - t0:.0f} s", flush=True)
        return rep, " ".join(shlex.quote(c) for c in shown)

    @staticmethod
    def steal_s():
        """Seconds the hypervisor took from this guest so far, summed over its CPUs (the 'steal'
        column of /proc/stat's cpu line); None where that is not available."""
        try:
            with open("/proc/stat") as f:
                fields = f.readline().split()
            return int(fields[8]) / os.sysconf("SC_CLK_TCK") if fields[0] == "cpu" and len(fields) > 8 else None
        except (OSError, ValueError, IndexError):
            return None

    # ---- report helpers -----------------------------------------------------------------
    @staticmethod
    def steady(rep):
        """Frames after the initialisation frame (frame 0 runs slam.init_iters mapping iterations)."""
        return rep["frames"][1:]

    @staticmethod
    def model_s(rep, frames):
        mhz = rep["config"]["clock"]["freq_mhz"]
        return sum(f["accel_cycles"] / (mhz * 1e6) + f["sm_ns"] * 1e-9 for f in frames)

    def figures(self, rep):
        st = self.steady(rep)
        nonkf = [f for f in st if not f["keyframe"]]
        t_all = self.model_s(rep, st)
        t_trk = self.model_s(rep, nonkf)
        e_all = sum(f["energy_j"] for f in st)
        s = rep["summary"]
        return {
            "frames": len(st), "nonkf": len(nonkf),
            "fps_tracking": len(nonkf) / t_trk if t_trk > 0 else None,
            "fps_overall": len(st) / t_all if t_all > 0 else None,
            "energy_per_frame_j": e_all / len(st) if st else None,
            "power_w": e_all / t_all if t_all > 0 else None,
            "time_per_frame_s": t_all / len(st) if st else None,
            "ate_cm": None if s["ate_rmse_m"] is None else 100 * s["ate_rmse_m"],
            "psnr_db": s["psnr_db"],
            "gaussians": s["gaussians_final"],
            # Depth complexity over the tracking iterations at their rendered resolution.
            "visited_per_px": s.get("fragments_visited_per_pixel"),
            "blended_per_px": s.get("fragments_blended_per_pixel"),
            "early_termination": s.get("early_termination_fraction"),
        }

    def host_figures(self, rep):
        h = rep["host"]
        fr = rep["frames"]
        walls = h["frame_wall_s"]
        nonkf = [i for i, f in enumerate(fr) if i > 0 and not f["keyframe"]]
        its = sum(fr[i]["tracking_iterations"] + fr[i]["refine_iterations"] for i in nonkf)
        tw = sum(walls[i] for i in nonkf)
        return {
            "wall_s": h["wall_s"],
            "s_per_frame": h["s_per_frame"],
            "s_per_tracking_iteration": tw / its if its else None,
            "tracking_iterations": its,
            "cycles_per_host_s": h["simulated_cycles_per_host_s"],
            "peak_rss_mib": h["peak_rss_mib"],
            "profile": {(k + " (concurrent: background job)" if v.get("concurrent") else k): v["s"]
                        for k, v in h["profile"].items()},
            "unaccounted_s": h["unaccounted_s"],
            "steal_s": rep.get("_bench_steal_s"),
            "gaussians": rep["summary"]["gaussians_final"],
        }

    def save(self, group, obj):
        self.data[group] = obj
        with open(os.path.join(self.results, f"{group}.json"), "w") as f:
            json.dump(obj, f, indent=2)

    # ---- groups -------------------------------------------------------------------------
    def speed(self):
        """Platform vs functional on the same inputs: host time per frame / tracking iteration.
        The engines run alternately, `reps` times each (the machine's speed drifts between
        runs); the figures are medians, the spread is the range of the per-pair ratios."""
        q = self.quick
        frames, size = (3, "64x48") if q else (12, "160x120")
        reps = 1 if q else 5
        base = ["--set", "slam.init_iters=20"] if q else []
        out = {"frames": frames, "size": size, "repetitions": reps, "runs": {}, "all": {"functional": [], "platform": []}}
        for i in range(reps):
            for eng in ("functional", "platform"):
                rep, cmd = self.run(f"speed-{eng}-{i}", base, engine=eng, frames=frames, size=size)
                out["all"][eng].append({"cmd": cmd, **self.host_figures(rep)})

        def median_run(runs):
            return sorted(runs, key=lambda r: r["wall_s"])[len(runs) // 2]

        def med(xs):
            xs = sorted(xs)
            return xs[len(xs) // 2]

        fa, pa = out["all"]["functional"], out["all"]["platform"]
        out["runs"] = {"functional": median_run(fa), "platform": median_run(pa)}
        out["overhead_wall"] = med([r["wall_s"] for r in pa]) / med([r["wall_s"] for r in fa])
        pair = [p["wall_s"] / f["wall_s"] for f, p in zip(fa, pa)]
        out["overhead_wall_pairs"] = [min(pair), max(pair)]
        if all(r["s_per_tracking_iteration"] for r in fa + pa):
            out["overhead_tracking_iteration"] = (med([r["s_per_tracking_iteration"] for r in pa]) /
                                                  med([r["s_per_tracking_iteration"] for r in fa]))
            pit = [p["s_per_tracking_iteration"] / f["s_per_tracking_iteration"] for f, p in zip(fa, pa)]
            out["overhead_tracking_iteration_pairs"] = [min(pit), max(pit)]
        self.save("speed", out)

    def scaling(self):
        """Host time vs resolution and vs Gaussian count (platform and functional)."""
        q = self.quick
        common = ["--algo", "baseline", "--set", "slam.init_iters=" + ("5" if q else "30"),
                  "--set", "slam.mapping_iters=" + ("2" if q else "10"),
                  "--set", "slam.tracking_iters=" + ("5" if q else "30")]
        frames = 2 if q else 4
        res_points = [("64x48", 32), ("96x72", 32)] if q else [("320x240", 4), ("640x480", 4), ("1200x680", 4)]
        gs_points = [("96x72", 8), ("96x72", 2)] if q else [("640x480", 12), ("640x480", 3), ("640x480", 1),
                                                              ("1200x680", 2)]
        out = {"resolution": [], "gaussians": []}
        for key, pts in (("resolution", res_points), ("gaussians", gs_points)):
            for size, ds in pts:
                row = {"size": size, "pcd_downsample_init": ds}
                for eng in ("functional", "platform"):
                    rep, cmd = self.run(f"scale-{key}-{size}-{ds}-{eng}",
                                        common + ["--set", f"slam.pcd_downsample_init={ds}"], engine=eng,
                                        frames=frames, size=size)
                    row[eng] = {"cmd": cmd, **self.host_figures(rep)}
                f, p = row["functional"], row["platform"]
                row["overhead_tracking_iteration"] = (p["s_per_tracking_iteration"] / f["s_per_tracking_iteration"]
                                                      if f["s_per_tracking_iteration"] else None)
                out[key].append(row)
        self.save("scaling", out)

    def functional_key(self):
        """What a functional-engine map depends on: the committed trees of the golden library, the
        host SLAM and the dataset loaders (git; not the platform backend or the driver), the configuration's functional sections, and uncommitted changes to
        those trees; without git, the binary's mtime. Timing-model changes keep the cached maps."""
        if getattr(self, "_fkey", None):
            return self._fkey
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        dirs = ["golden", "host/slam", "host/dataset"]  # what the functional engine runs
        def git(*a):
            return subprocess.run(["git", "-C", root] + list(a), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                  text=True)
        trees = [git("rev-parse", f"HEAD:{d}") for d in dirs]
        dirty = git("diff", "HEAD", "--", *dirs)
        if any(t.returncode != 0 for t in trees) or dirty.returncode != 0:
            self._fkey = str(os.path.getmtime(self.vp))
            return self._fkey
        dump = subprocess.run([self.vp, "--dump-config"], stdout=subprocess.PIPE, text=True).stdout
        sections, keep, cur = ("gs", "slam", "algo", "tile"), [], None
        for line in dump.splitlines():
            if line and not line.startswith(" "):
                cur = line.rstrip(":")
            if cur in sections:
                keep.append(line.split("#")[0].rstrip())
        import hashlib
        self._fkey = hashlib.sha1(("|".join(t.stdout.strip() for t in trees) + dirty.stdout + "\n".join(keep))
                                  .encode()).hexdigest()[:12]
        return self._fkey

    def init_map(self, size, init_opts):
        """Frame 0's map of the built-in scene at `size` after MonoGS's initialisation, computed
        once with the functional engine and cached under build/bench-cache (delete it to
        recompute); the key holds the size, the initialisation options and functional_key()."""
        import hashlib
        key = hashlib.sha1((" ".join(init_opts) + f"|{size}|{self.functional_key()}").encode()).hexdigest()[:10]
        cache = os.path.join(os.path.dirname(self.results.rstrip("/")), "..", "build", "bench-cache")
        cache = os.path.abspath(cache)
        path = os.path.join(cache, f"init-{size}-{key}.ply")
        if not os.path.exists(path):
            os.makedirs(cache, exist_ok=True)
            rep, _ = self.run(f"init-{size}", init_opts, engine="functional", frames=1, size=size)
            import shutil
            shutil.copyfile(os.path.join(self.runs_dir, f"init-{size}", "map.ply"), path)
        return path

    def paper_scene(self, size, frames=5):
        """Options of the modelled-results runs at a paper resolution: frame 0 is MonoGS's
        initialisation (1/32 of the pixels, slam.init_iters = 1050 mapping iterations with its
        densification and opacity pruning: the defaults), cached (init_map)."""
        if self.quick:
            return ["--set", "slam.init_iters=10", "--set", "slam.mapping_iters=5",
                    "--set", "slam.tracking_iters=20"], 3, "64x48"
        # A slow configuration's frame (50 iterations in one RTGS_execute) outlasts the default
        # 0.1 s flag timeout of simulated time: allow 10 s.
        opts = ["--set", "slam.mapping_iters=30", "--set", "slam.tracking_iters=50",
                "--set", "sim.flag_timeout_us=1e7"]
        return opts + ["--init-map", self.init_map(size, [])], frames, size

    def grown_map(self, size):
        """The map after `GROW` frames of the default SLAM from MonoGS's initialisation (paper_scene),
        functional engine, cached under build/bench-cache like init_map: a map a longer sequence
        builds (the memory regime the paper's full sequences see). Each size grows its own map: at
        1200x680 a keyframe adds 2.7x the points of one at 640x480 (slam.pcd_downsample keeps a
        fixed share of the valid depth pixels), so that map can outgrow the 2 MB L2 where the
        640x480 map (1.7 MB; rendered at 1200x680 until 2026-12-22: 1.9 MB) does not. Growing it
        was estimated at some three hours of this 2-core host; it is cached like the others.
        Returns (path, frames grown, size grown at)."""
        import hashlib
        import shutil
        opts, _, sz = self.paper_scene(size)
        frames = 4 if self.quick else 100
        key = hashlib.sha1((" ".join(opts) + f"|{sz}|{frames}|{self.functional_key()}").encode()).hexdigest()[:10]
        cache = os.path.abspath(os.path.join(os.path.dirname(self.results.rstrip("/")), "..", "build", "bench-cache"))
        path = os.path.join(cache, f"grown-{sz}-{frames}-{key}.ply")
        if not os.path.exists(path):
            os.makedirs(cache, exist_ok=True)
            self.run(f"grow-{sz}", opts, engine="functional", frames=frames, size=sz)
            shutil.copyfile(os.path.join(self.runs_dir, f"grow-{sz}", "map.ply"), path)
        return path, frames, sz

    @staticmethod
    def comparisons(rtgs, gpu_base, gpu_same):
        """The paper's definition (RTGS hardware + algorithm against the edge GPU running the base
        algorithm, keyframes included) and the same-algorithm hardware ratio."""
        def ratio(a, b):
            return a / b if a and b else None
        return {
            "paper_definition": {
                "speedup_overall": ratio(gpu_base["time_per_frame_s"], rtgs["time_per_frame_s"]),
                "speedup_tracking": ratio(rtgs["fps_tracking"], gpu_base["fps_tracking"]),
                "energy_eff": ratio(gpu_base["energy_per_frame_j"], rtgs["energy_per_frame_j"]),
            },
            "same_algorithm": {
                "speedup_overall": ratio(gpu_same["time_per_frame_s"], rtgs["time_per_frame_s"]),
                "speedup_tracking": ratio(rtgs["fps_tracking"], gpu_same["fps_tracking"]),
                "energy_eff": ratio(gpu_same["energy_per_frame_j"], rtgs["energy_per_frame_j"]),
            },
        }

    def modelled(self):
        """Modelled FPS / energy for rtgs, baseline and the edge-GPU reference (same algorithm),
        and the edge GPU running the base algorithm (the paper's comparison point)."""
        out = {"rows": []}
        for size in (["64x48"] if self.quick else ["640x480", "1200x680"]):
            opts, frames, sz = self.paper_scene(size, frames=11)  # frames 1..10: keyframe(s) included
            row = {"size": sz}
            for hw, algo in (("rtgs", None), ("baseline", None), ("edge-gpu", None), ("edge-gpu", "baseline")):
                tag = hw if algo is None else f"{hw}-{algo}"
                args = ["--hw", hw] + (["--algo", algo] if algo else []) + opts
                rep, cmd = self.run(f"model-{sz}-{tag}", args, frames=frames, size=sz)
                row[tag] = {"cmd": cmd, **self.figures(rep)}
                if hw == "rtgs":
                    row["cross_checks"] = rep["units"]["cross_checks"]
                    row["workload_imbalance"] = rep["units"]["workload_imbalance"]
            r, g = row["rtgs"], row["edge-gpu"]
            row["speedup_vs_edge_gpu"] = g["time_per_frame_s"] / r["time_per_frame_s"]
            row["energy_eff_vs_edge_gpu"] = g["energy_per_frame_j"] / r["energy_per_frame_j"]
            row["speedup_tracking_vs_edge_gpu"] = (r["fps_tracking"] / g["fps_tracking"]
                                                   if r["fps_tracking"] and g["fps_tracking"] else None)
            row.update(self.comparisons(r, row["edge-gpu-baseline"], g))
            out["rows"].append(row)
        self.save("modelled", out)

    @staticmethod
    def memory_figures(rep):
        m = rep.get("memory", {})
        l2, d = m.get("l2", {}), m.get("dram", {})
        st = Bench.steady(rep)
        gs = rep["config"]["gs"]
        # The Gaussian store at the end: position, SH (f_dc + f_rest), opacity, scale, rotation (fp32).
        per = 4 * (3 + 3 * (gs["sh_degree"] + 1) ** 2 + 1 + (1 if gs["isotropic"] else 3) + 4)
        store = rep["summary"]["gaussians_final"] * per if st else None
        return {"l2_hit_rate": l2.get("hit_rate"), "l2_utilization": l2.get("utilization"),
                "dram_utilization": d.get("bus_utilization"), "dram_bytes": (d.get("bytes_read") or 0) + (d.get("bytes_written") or 0),
                "dram_row_hit_rate": d.get("row_hit_rate"), "dram_reordered": d.get("reordered"),
                "dram_requests": d.get("requests"), "store_bytes": store,
                "simulated_s": rep["summary"].get("simulated_seconds")}

    def calibrate_edge_gpu(self, rep):
        """The edge GPU's per-fragment cost that makes the ONX reproduce MonoGS's tracking FPS of the
        paper's Table 1 (Replica, 1200x680, 50 iterations per frame) on this workload: the ONX
        iteration time minus the model's other kernels (preprocessing, sorting, preprocessing BP per
        Gaussian and key) over the forward fragments plus the BP entries at the configured BP/forward
        cost ratio. From the non-keyframes of an edge-GPU base-algorithm run."""
        sm = rep["config"]["sm"]
        fr = [f for f in self.steady(rep) if not f["keyframe"] and f.get("fragments_bp") is not None]
        its = sum(f["tracking_iterations"] + f["refine_iterations"] for f in fr)
        if not its:
            return None
        per = lambda k: sum(f[k] for f in fr) / its  # noqa: E731
        n = sum(f["gaussians"] * (f["tracking_iterations"] + f["refine_iterations"]) for f in fr) / its
        keys, vis, bp = per("intersections"), per("fragments_visited"), per("fragments_bp")
        ratio = sm["render_bp_ns_per_fragment"] / sm["render_ns_per_fragment"]
        other_ns = n * (sm["preprocess_ns_per_gaussian"] + sm["preprocess_bp_ns_per_gaussian"]) + keys * sm["sort_ns_per_key"]
        out = {"iterations": its, "gaussians": n, "keys": keys, "visited": vis, "bp_entries": bp,
               "pixels": per("pixels_rendered"), "bp_over_forward_cost": ratio, "other_ns": other_ns,
               "configured_ns_per_fragment": sm["render_ns_per_fragment"], "derived": {}}
        lo, hi = PAPER["onx_monogs_tracking_fps"]
        for tag, fps in (("slow", lo), ("mid", (lo + hi) / 2), ("fast", hi)):
            t_ns = 1e9 / (fps * PAPER["onx_iterations_per_frame"])
            out["derived"][tag] = {"onx_fps": fps, "iteration_ns": t_ns,
                                   "ns_per_fragment": (t_ns - other_ns) / (vis + ratio * bp) if vis + ratio * bp > 0 else None}
        return out

    def memory(self):
        """Maps grown over 100 frames (640x480 and 1200x680): the memory regime (the map beyond the
        2 MB L2) with the DRAM and L2 utilisation next to the paper's, the paper's comparisons on it,
        and the edge GPU's per-fragment cost calibrated on it (1200x680)."""
        out = {"rows": []}
        for size in (["64x48"] if self.quick else ["640x480", "1200x680"]):
            grown, grew, grown_at = self.grown_map(size)
            opts, _, sz = self.paper_scene(size)
            i = opts.index("--init-map") if "--init-map" in opts else None
            opts = (opts[:i] + opts[i + 2:] if i is not None else opts) + ["--init-map", grown]
            frames = 3 if self.quick else 6  # frames 1..5: the keyframe at 5 included
            row = {"size": sz, "grown_frames": grew, "grown_at": grown_at}
            for hw, algo in (("rtgs", None), ("edge-gpu", "baseline"), ("edge-gpu", None)):
                tag = hw if algo is None else f"{hw}-{algo}"
                args = ["--hw", hw] + (["--algo", algo] if algo else []) + opts
                rep, cmd = self.run(f"mem-{sz}-{tag}", args, frames=frames, size=sz)
                row[tag] = {"cmd": cmd, **self.figures(rep), **self.memory_figures(rep)}
                if tag == "edge-gpu-baseline" and (self.quick or sz == "1200x680"):
                    row["edge_gpu_calibration"] = self.calibrate_edge_gpu(rep)
            row.update(self.comparisons(row["rtgs"], row["edge-gpu-baseline"], row["edge-gpu"]))
            out["rows"].append(row)
        self.save("memory", out)

    def ablation(self):
        """The paper's breakdown: each technique added on top of the previous ones."""
        opts, frames, sz = self.paper_scene("640x480")
        off = ["--hw", "baseline", "--algo", "baseline"]
        steps = [("all off (baseline)", [])]
        acc = []
        for name, sets in [("RE/PE pipelining", ["tech.re_pe_pipelining=true"]), ("GMU", ["tech.gmu=true"]),
                           ("R&B reuse", ["tech.rb_reuse=true"]),
                           ("WSU + streaming", ["tech.wsu_pairing=true", "tech.subtile_streaming=true"]),
                           ("adaptive pruning", ["algo.adaptive_pruning=true"]),
                           ("dynamic downsampling", ["algo.dynamic_downsampling=true"])]:
            acc = acc + sets
            steps.append((name, list(acc)))
        out = {"size": sz, "steps": []}
        # The edge GPU on the same frames: the paper's first factor (RE/PE design, 2.49x) may be
        # read against it rather than against the units with every technique off.
        rep, cmd = self.run("ablation-edge-gpu", ["--hw", "edge-gpu", "--algo", "baseline"] + opts, frames=frames,
                            size=sz)
        out["edge_gpu"] = {"cmd": cmd, **self.figures(rep)}
        prev = None
        for i, (name, sets) in enumerate(steps):
            args = off + opts
            for s in sets:
                args += ["--set", s]
            rep, cmd = self.run(f"ablation-{i}", args, frames=frames, size=sz)
            fig = self.figures(rep)
            row = {"step": name, "cmd": cmd, **fig,
                   "workload_imbalance": rep["units"]["workload_imbalance"],
                   "gradient_merging": rep["units"].get("gradient_merging")}
            row["speedup_step"] = prev["time_per_frame_s"] / fig["time_per_frame_s"] if prev else None
            row["speedup_cumulative"] = (out["steps"][0]["time_per_frame_s"] / fig["time_per_frame_s"]
                                         if prev else 1.0)
            out["steps"].append(row)
            prev = fig
        # The last step with each downsampling reading (docs/slam.md): its factor over the pruning row.
        full = off + opts
        for st in steps[-1][1]:
            full += ["--set", st]
        out["downsampling_modes"] = self.ablation_ds_modes(full, out["steps"], frames, sz)
        # Workload imbalance: WSU + streaming on vs off (the step that adds them).
        before = next(s for s in out["steps"] if s["step"] == "R&B reuse")["workload_imbalance"]
        after = next(s for s in out["steps"] if s["step"] == "WSU + streaming")["workload_imbalance"]
        out["imbalance"] = {
            "lane_idle_before": before["lane_idle_fraction"], "lane_idle_after": after["lane_idle_fraction"],
            "spread_before": before["re_load_spread"], "spread_after": after["re_load_spread"],
            "lane_idle_reduction": (1 - after["lane_idle_fraction"] / before["lane_idle_fraction"]
                                    if before["lane_idle_fraction"] else None),
        }
        self.save("ablation", out)

    def ablation_ds_modes(self, full_args, steps, frames, sz):
        """Dynamic downsampling's frame-level factor (over the 'adaptive pruning' row) for each
        algo.downsample_mode; the default (subsample) is the ablation's last row."""
        prune = next(s for s in steps if s["step"] == "adaptive pruning")
        last = steps[-1]
        rows = [{"mode": "subsample", "cmd": last["cmd"], "time_per_frame_s": last["time_per_frame_s"],
                 "speedup_over_pruning": prune["time_per_frame_s"] / last["time_per_frame_s"],
                 "ate_cm": last["ate_cm"], "psnr_db": last["psnr_db"], "visited_per_px": last.get("visited_per_px"),
                 "blended_per_px": last.get("blended_per_px")}]
        for mode in ("area", "raster"):
            rep, cmd = self.run(f"ablation-ds-{mode}", full_args + ["--set", f"algo.downsample_mode={mode}"],
                                frames=frames, size=sz)
            fig = self.figures(rep)
            rows.append({"mode": mode, "cmd": cmd, "time_per_frame_s": fig["time_per_frame_s"],
                         "speedup_over_pruning": prune["time_per_frame_s"] / fig["time_per_frame_s"],
                         "ate_cm": fig["ate_cm"], "psnr_db": fig["psnr_db"],
                         "visited_per_px": fig["visited_per_px"], "blended_per_px": fig["blended_per_px"]})
        return rows

    def accuracy(self):
        """ATE / PSNR over seeds of the built-in scene (functional engine, runs in parallel):
        --algo baseline vs rtgs at the issue's scale, the pruning-cap sweep on the default, and
        each algorithm reading (prune scope, K rule, downsampling mode, keyframe policy)."""
        q = self.quick
        seeds = [1, 2] if q else [1, 2, 3, 4, 5]
        frames, size = (4, "64x48") if q else (100, "320x240")
        sframes, ssize = (4, "64x48") if q else (30, "160x120")
        base = ["--set", "slam.init_iters=40", "--set", "slam.mapping_iters=10"] if q else []
        jobs = max(1, os.cpu_count() or 1)

        def one(tag, args, fr, sz):
            """The runs of one configuration over the seeds: per-seed figures, mean and spread."""
            def go(seed):
                rep, cmd = self.run(f"acc-{tag}-s{seed}", base + args + ["--seed", str(seed)], engine="functional",
                                    frames=fr, size=sz)
                s = rep["summary"]
                return {"seed": seed, "cmd": cmd, "ate_mm": 1000 * s["ate_rmse_m"], "psnr_db": s["psnr_db"],
                        "pruned": s["gaussians_pruned"], "gaussians": s["gaussians_final"],
                        "keyframes": s["keyframes"],
                        "visited_per_px": s["fragments_visited_per_pixel"],
                        "tracking_iterations": sum(f["tracking_iterations"] + f["refine_iterations"]
                                                   for f in rep["frames"][1:]),
                        "tracking_pixels": sum(f["pixels_rendered"] for f in rep["frames"][1:]),
                        "tracking_fragments": sum(f["fragments_visited"] for f in rep["frames"][1:]),
                        "tracking_blended": sum(f["fragments_blended"] for f in rep["frames"][1:])}
            with ThreadPoolExecutor(max_workers=jobs) as ex:
                per = list(ex.map(go, seeds))
            row = {"tag": tag, "args": args, "frames": fr, "size": sz, "seeds": per}
            for k in ("ate_mm", "psnr_db", "pruned", "tracking_fragments", "tracking_blended", "tracking_iterations"):
                xs = [r[k] for r in per if r[k] is not None]
                row[k + "_mean"] = statistics.mean(xs) if xs else None
                row[k + "_sd"] = statistics.pstdev(xs) if len(xs) > 1 else 0.0
            return row

        out = {"seeds": seeds, "frames": frames, "size": size, "sweep_frames": sframes, "sweep_size": ssize,
               "algo": {}, "prune_cap": [], "readings": []}
        # --accuracy-parts: the parts not run now are read back from the previous results.
        parts = self.acc_parts
        prev_path = os.path.join(self.results, "accuracy.json")
        prev = {}
        if parts != {"algo", "caps", "readings"} and os.path.exists(prev_path):
            with open(prev_path) as f:
                prev = json.load(f)
        if "algo" in parts:
            for algo in ("baseline", "rtgs"):
                out["algo"][algo] = one(f"algo-{algo}", ["--algo", algo], frames, size)
        else:
            out["algo"] = {k: v for k, v in prev.get("algo", {}).items() if "seeds" in v}  # this format only
            for k in ("frames", "size", "targets") if out["algo"] else ():
                if k in prev:
                    out[k] = prev[k]
        a, b = out["algo"].get("baseline"), out["algo"].get("rtgs")
        if a and b and "algo" in parts and a["ate_mm_mean"] is not None and b["ate_mm_mean"] is not None and a["psnr_db_mean"] and b["psnr_db_mean"]:
            out["targets"] = {
                "psnr_ratio": b["psnr_db_mean"] / a["psnr_db_mean"],
                "ate_limit_mm": 1.05 * a["ate_mm_mean"] + 0.5,
                "met": b["psnr_db_mean"] >= 0.95 * a["psnr_db_mean"] and b["ate_mm_mean"] <= 1.05 * a["ate_mm_mean"] + 0.5,
            }
        if "caps" not in parts:
            out["prune_cap"] = prev.get("prune_cap", [])
        for cap in ([] if "caps" not in parts else [0.5] if q else [0.2, 0.35, 0.5, 0.65, 0.8]):
            # prune_fraction 0.3 so that the cap binds (with the default 0.1 a frame prunes ~30 %:
            # every cap >= 0.35 gives the same run).
            row = one(f"cap-{cap}", ["--algo", "rtgs", "--set", f"algo.prune_cap={cap}",
                                     "--set", "algo.prune_fraction=0.3"], sframes, ssize)
            row["cap"] = cap
            out["prune_cap"].append(row)
        readings = [
            ("baseline", "--algo baseline", ["--algo", "baseline"]),
            ("rtgs (default)", "--algo rtgs", ["--algo", "rtgs"]),
            ("pruning only", "dynamic_downsampling=false", ["--algo", "rtgs", "--set", "algo.dynamic_downsampling=false"]),
            ("  scope tracking", "+ prune_scope=tracking", ["--algo", "rtgs", "--set", "algo.dynamic_downsampling=false",
                                                             "--set", "algo.prune_scope=tracking"]),
            ("  scope map", "+ prune_scope=map", ["--algo", "rtgs", "--set", "algo.dynamic_downsampling=false",
                                                   "--set", "algo.prune_scope=map"]),
            ("  K from K0", "+ prune_k_rule=from_k0", ["--algo", "rtgs", "--set", "algo.dynamic_downsampling=false",
                                                        "--set", "algo.prune_k_rule=from_k0"]),
            ("downsampling only", "adaptive_pruning=false", ["--algo", "rtgs", "--set", "algo.adaptive_pruning=false"]),
            ("  mode area", "+ downsample_mode=area", ["--algo", "rtgs", "--set", "algo.adaptive_pruning=false",
                                                        "--set", "algo.downsample_mode=area"]),
            ("  mode raster", "+ downsample_mode=raster", ["--algo", "rtgs", "--set", "algo.adaptive_pruning=false",
                                                            "--set", "algo.downsample_mode=raster"]),
            ("baseline, covisibility keyframes", "--algo baseline, keyframe_policy=covisibility",
             ["--algo", "baseline", "--set", "slam.keyframe_policy=covisibility"]),
            ("rtgs, covisibility keyframes", "--algo rtgs, keyframe_policy=covisibility",
             ["--algo", "rtgs", "--set", "slam.keyframe_policy=covisibility"]),
        ]
        if q:
            readings = readings[:3]
        if "readings" not in parts:
            readings = []
            out["readings"] = prev.get("readings", [])
        for i, (name, short, args) in enumerate(readings):
            row = one(f"reading-{i}", args, sframes, ssize)
            row["reading"] = name
            row["short"] = short
            out["readings"].append(row)
        self.save("accuracy", out)

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vp", required=True, help="path of the rtgs-vp binary")
    ap.add_argument("--quick", action="store_true", help="tiny inputs: a smoke test of the whole pipeline")
    ap.add_argument("--results", default="bench/results")
    ap.add_argument("--docs", default="docs/results.md")
    ap.add_argument("--plots", default="docs/img")
    ap.add_argument("--accuracy-parts", default="algo,caps,readings",
                    help="parts of the accuracy group to run: algo (baseline vs rtgs over the seeds at 320x240, "
                         "100 frames: the long part), caps, readings; the others are read back")
    ap.add_argument("--resume", action="store_true",
                    help="read back every run whose folder holds the report of the same command by the same binary")
    ap.add_argument("--only", default="speed,scaling,modelled,memory,ablation,accuracy",
                    help="comma list of groups to run (the others are read back from --results)")
    args = ap.parse_args()
    if not os.access(args.vp, os.X_OK):
        raise SystemExit(f"bench: '{args.vp}' is not an executable rtgs-vp")
    b = Bench(args)
    t0 = time.time()
    groups = ["speed", "scaling", "modelled", "memory", "ablation", "accuracy"]
    only = set(args.only.split(","))
    unknown = only - set(groups)
    if unknown:
        raise SystemExit(f"bench: unknown group(s) {sorted(unknown)} (allowed: {','.join(groups)})")
    prev_meta = {}
    if os.path.exists(os.path.join(b.results, "meta.json")):
        with open(os.path.join(b.results, "meta.json")) as f:
            prev_meta = json.load(f)
    commit = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse", "--short", "HEAD"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout.strip() or None
    group_meta = dict(prev_meta.get("groups", {})) if only != set(groups) else {}
    for g in groups:
        if g in only:
            print(f"bench: {g}", flush=True)
            tg = time.time()
            getattr(b, g)()
            group_meta[g] = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "commit": commit,
                             "seconds": time.time() - tg}
        else:
            path = os.path.join(b.results, f"{g}.json")
            if os.path.exists(path):
                with open(path) as f:
                    b.data[g] = json.load(f)
    before = os.path.join(b.results, "speed-before.json")  # the speed group before issue 26 (kept by hand)
    if os.path.exists(before):
        with open(before) as f:
            b.data["speed_before"] = json.load(f)
    meta = {"host": host_platform.node(), "cpus": os.cpu_count(), "quick": args.quick,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "bench_wall_s": time.time() - t0,
            "vp_version": subprocess.run([b.vp, "--version"], stdout=subprocess.PIPE, text=True).stdout.strip(),
            "groups": group_meta}
    b.save("meta", meta)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import report  # noqa: E402  (plots + markdown)
    report.write(b.data, PAPER, b.docs, b.plots)
    print(f"bench: done in {time.time() - t0:.0f} s; {b.docs}, {b.plots}, {b.results}")


if __name__ == "__main__":
    main()
