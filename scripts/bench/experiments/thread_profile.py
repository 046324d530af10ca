#!/usr/bin/env python3
"""Per-thread host-time breakdown of a perf recording (see thread-profile.sh).

Reads `perf script -F tid,ip,sym` output with call chains on stdin. Prints each thread's share
of the samples, then, for the SystemC thread (the one whose samples most often run inside the
SystemC scheduler or a SystemC process), the share of each part: a sample counts for the first
part in PARTS whose pattern matches any frame of its call chain."""
import collections
import re
import sys

# (part, pattern on a frame's symbol), first match wins: the unit processes before the scheduler
# that runs them, the golden arithmetic by the step that calls it.
PARTS = [
    ("GSC port process (tag walk, L2, DRAM)", r"GaussianSharingCache::serve"),
    ("GSC blocking requests", r"GaussianSharingCache::b_transport"),
    ("forward pass (golden)", r"golden::forward_into"),
    ("unit workload (timing.workload)", r"Accelerator::workload|Accelerator::build_work"),
    ("Rendering Engines", r"RenderingEngine::"),
    ("Preprocessing Engines", r"PreprocessingEngine::"),
    ("Stage Buffer", r"StageBuffer"),
    ("GMUs", r"GradientMergingUnit"),
    ("WSUs", r"WorkloadSchedulingUnit"),
    ("Merging Tree, Pose Unit", r"MergingTree|PoseUnit"),
    ("SM kernels (firmware)", r"sm_run_frame|firmware::kernel_"),
    ("accelerator (update, transfers, counters)", r"Accelerator::"),
    ("host SLAM and platform backend", r"PlatformBackend|slam::Slam"),
    ("SystemC scheduler", r"sc_core::|sc_cor|qt_"),
]


def samples(stream):
    """(tid, [symbol, ...] leaf first) per sample."""
    tid, frames = None, []
    for line in stream:
        line = line.rstrip("\n")
        if not line.strip():
            if tid is not None:
                yield tid, frames
            tid, frames = None, []
            continue
        if tid is None:
            tid = line.split()[0]
        else:
            frames.append(re.sub(r"^\s*[0-9a-f]+\s+", "", line).strip())
    if tid is not None:
        yield tid, frames


def main():
    per_thread = collections.Counter()
    systemc_hits = collections.Counter()
    data = []
    for tid, frames in samples(sys.stdin):
        per_thread[tid] += 1
        if any(re.search(r"sc_core::sc_simcontext::simulate|sc_thread_cor_fn|sc_method_process", f) for f in frames):
            systemc_hits[tid] += 1
        data.append((tid, frames))
    total = sum(per_thread.values())
    if total == 0:
        sys.exit("thread_profile: no samples in the input (was perf script given call chains?)")
    print(f"{total} samples")
    print("\n| thread | samples | share |\n|---|---|---|")
    for tid, n in per_thread.most_common():
        tag = " (SystemC)" if systemc_hits and tid == systemc_hits.most_common(1)[0][0] else ""
        print(f"| {tid}{tag} | {n} | {100 * n / total:.1f} % |")
    if not systemc_hits:
        sys.exit("thread_profile: no thread ran the SystemC scheduler (not a platform run?)")
    sc = systemc_hits.most_common(1)[0][0]
    parts = collections.Counter()
    for tid, frames in data:
        if tid != sc:
            continue
        for name, pat in PARTS:
            if any(re.search(pat, f) for f in frames):
                parts[name] += 1
                break
        else:
            parts["other"] += 1
    n = per_thread[sc]
    print(f"\nSystemC thread {sc}: {n} samples\n\n| part | share |\n|---|---|")
    for name, k in parts.most_common():
        print(f"| {name} | {100 * k / n:.1f} % |")


if __name__ == "__main__":
    main()
