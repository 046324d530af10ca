// rtgs-vp report.html: draws the run's data (the JSON in #rtgs-data) with Chart.js. Every chart
// container gets data-drawn="1" once drawn (or "none" when the run has no such data); the body
// gets data-status="ready" and data-errors="N" (script errors, console.error, failed
// resources), which the browser test reads.
(function () {
  "use strict";
  var errors = [];
  function recordError(msg) {
    errors.push(String(msg));
    document.body.dataset.errors = String(errors.length);
  }
  window.addEventListener("error", function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) recordError("failed resource: " + (t.src || t.href));
    else recordError(e.message || "script error");
  }, true);
  window.addEventListener("unhandledrejection", function (e) { recordError("unhandled rejection: " + e.reason); });
  var consoleError = console.error;
  console.error = function () {
    recordError(Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  };
  document.body.dataset.errors = "0";

  var D = JSON.parse(document.getElementById("rtgs-data").textContent);
  var R = D.report || {};
  var S = R.summary || {};
  var F = R.frames || [];
  var U = R.units || null;
  var cfg = R.config || {};
  var mhz = (cfg.clock && cfg.clock.freq_mhz) || 500;
  var palette = ["#2f6fde", "#e8743b", "#19a979", "#ed4a7b", "#945ecf", "#13a4b4", "#d4a10a", "#6c8893", "#bf399e", "#525df4"];

  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined || (typeof v === "number" && !isFinite(v))) return "—";
    if (typeof v !== "number") return String(v);
    if (Number.isInteger(v) && Math.abs(v) < 1e15) return v.toLocaleString("en-US");
    if (digits === undefined) digits = 3;
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e6 || a < 1e-3)) return v.toExponential(2);
    return Number(v.toPrecision(digits)).toLocaleString("en-US", { maximumFractionDigits: 6 });
  }
  // A rate in percent with the digits it needs: 99.97 %, not 100 % (exactly 1 stays 100 %).
  function pct(r) {
    if (r === null || r === undefined || !isFinite(r)) return "—";
    var p = 100 * r;
    if (r === 1 || r === 0) return String(p) + " %";
    var d = 1;
    while (d < 6 && (Number(p.toFixed(d)) >= 100 || Number(p.toFixed(d)) <= 0)) ++d;
    return (p >= 99 ? p.toFixed(Math.max(d, 2)) : fmt(p)) + " %";
  }
  function frameLabel(f) { return String(f.index) + (f.keyframe ? " KF" : ""); }
  function chartBox(name) { return document.querySelector('[data-chart="' + name + '"]'); }
  function noData(name, why) {
    var box = chartBox(name);
    box.innerHTML = "";
    box.appendChild(el("p", { class: "empty" }, why));
    box.style.height = "auto";
    box.dataset.drawn = "none";
  }
  function chart(name, config) {
    var box = chartBox(name);
    config.options = config.options || {};
    config.options.animation = false;
    config.options.responsive = true;
    if (config.options.aspectRatio) box.style.height = "auto";  // the chart's own shape (trajectory)
    else config.options.maintainAspectRatio = false;
    var c = new Chart(box.querySelector("canvas"), config);
    var points = 0;
    c.data.datasets.forEach(function (ds) { points += ds.data.length; });
    if (c.chartArea && c.chartArea.width > 0 && points > 0) box.dataset.drawn = "1";
    else recordError("chart '" + name + "' drew nothing");
    return c;
  }
  function ds(label, data, i, extra) {
    var d = { label: label, data: data, backgroundColor: palette[i % palette.length], borderColor: palette[i % palette.length] };
    for (var k in extra || {}) d[k] = extra[k];
    return d;
  }
  function stackedBars(name, labels, sets, yTitle, everyLabel) {
    var x = { stacked: true };
    if (everyLabel) x.ticks = { autoSkip: false, maxRotation: 90, minRotation: 90, font: { size: 9 } };  // one bar per unit: all named
    chart(name, {
      type: "bar",
      data: { labels: labels, datasets: sets },
      options: { scales: { x: x, y: { stacked: true, title: { display: !!yTitle, text: yTitle } } } }
    });
  }

  // ---- header and banners ------------------------------------------------------------
  var seq = R.sequence || {};
  document.getElementById("meta").textContent = [
    seq.name ? "sequence " + seq.name + " (" + seq.width + "×" + seq.height + ")" : null,
    "engine " + R.engine, S.hw ? "hardware " + S.hw : null,
    cfg.algo ? "algorithm " + (cfg.algo.adaptive_pruning || cfg.algo.dynamic_downsampling ? "rtgs" : "baseline") : null,
    "rtgs-vp " + R.rtgs_vp_version + (R.rtgs_vp_commit ? " (commit " + R.rtgs_vp_commit + ")" : "")
  ].filter(Boolean).join(" · ");
  var banners = document.getElementById("banners");
  if (S.error) banners.appendChild(el("div", { class: "banner error" }, "The run failed: " + S.error + " — this report covers the " + S.frames + " frame(s) completed before it."));
  else if (S.stopped_early) banners.appendChild(el("div", { class: "banner" }, "The run was stopped early — this report covers the " + S.frames + " frame(s) completed."));

  // ---- summary ---------------------------------------------------------------------------
  var rows = [
    ["frames / keyframes", fmt(S.frames) + " / " + fmt(S.keyframes), ""],
    ["ATE RMSE (cm)", S.ate_rmse_m === null || S.ate_rmse_m === undefined ? "— (no ground truth)" : fmt(S.ate_rmse_m * 100), "< 5 % change against the baseline algorithm"],
    ["PSNR (dB) / SSIM", fmt(S.psnr_db) + " / " + fmt(S.ssim), "< 5 % change against the baseline algorithm"],
    ["Gaussians at the end / pruned", fmt(S.gaussians_final) + " / " + fmt(S.gaussians_pruned), "pruning capped at 50 % of the in-view Gaussians"],
    ["modelled FPS, tracking frames", fmt(S.modelled_fps_tracking), "≥ 30 FPS end to end (TUM, Replica, ScanNet)"],
    ["modelled FPS, overall (with mapping)", fmt(S.modelled_fps_overall), ""],
    ["modelled energy per frame (mJ)", fmt(S.modelled_energy_per_frame_j * 1e3), ""],
    ["modelled power (W)", fmt(S.modelled_power_w), "8.11 W (28 nm, 500 MHz)"],
    ["fragments visited / blended per pixel", fmt(S.fragments_visited_per_pixel) + " / " + fmt(S.fragments_blended_per_pixel), ""],
    ["pixels terminated early", S.early_termination_fraction === null || S.early_termination_fraction === undefined ? "—" : fmt(S.early_termination_fraction * 100) + " %", ""],
    ["simulated time (s)", fmt(S.simulated_seconds), ""],
    ["host time (s)", fmt(S.sim_wall_s), ""]
  ];
  // --compare: this run against other runs of the same sequence (the paper's comparison first).
  (S.comparisons || []).forEach(function (c) {
    var x = function (v) { return v === null || v === undefined ? "—" : fmt(v) + "×"; };
    rows.push(["vs " + c.label + " (" + c.frames_compared + " frames)",
               "speed-up " + x(c.speedup_overall) + " overall, " + x(c.speedup_tracking) + " tracking; energy efficiency " + x(c.energy_efficiency),
               c.kind === "paper_definition" ? "up to 48.8× speed-up, 82.5× energy efficiency" : ""]);
  });
  var st = document.getElementById("summary-table");
  var hr = el("tr");
  ["", "this run", "paper"].forEach(function (h) { hr.appendChild(el("th", null, h)); });
  st.appendChild(hr);
  rows.forEach(function (r) {
    var tr = el("tr");
    tr.appendChild(el("td", null, r[0]));
    tr.appendChild(el("td", { class: "num" }, r[1]));
    tr.appendChild(el("td", null, r[2]));
    st.appendChild(tr);
  });

  // ---- what limits the frame rate -----------------------------------------------------------
  var parts = [["re_compute", "RE compute"], ["re_memory_stall", "RE memory stall"], ["re_subtile_wait", "RE waiting for subtiles"],
               ["re_merge_backpressure", "RE blocked by merging"], ["pe", "PE tail"], ["pose", "Pose Unit"],
               ["sm_kernels", "SM kernels"], ["host_driver", "host, driver, protocol"]];
  [["limits-tracking", false], ["limits-keyframes", true]].forEach(function (c) {
    var fr = F.filter(function (f) { return !!f.keyframe === c[1] && f.time_breakdown_ns && !f.fast_forwarded; });
    var any = fr.some(function (f) { return f.simulated_ns > 0; });
    if (!any) {
      noData(c[0], R.engine === "functional" ? "no modelled time: the functional engine runs the golden model alone"
                                             : "no " + (c[1] ? "keyframe" : "tracking frame") + " with modelled time");
      return;
    }
    var sets = parts.map(function (p, i) {
      return ds(p[1], fr.map(function (f) { return (f.time_breakdown_ns[p[0]] || 0) * 1e-6; }), i, { stack: "t" });
    });
    var longest = Math.max.apply(null, fr.map(function (f) { return f.simulated_ns * 1e-6; }));
    if (longest > 10)  // the real-time budget, once frames come near it
      sets.push(ds("33 ms (30 FPS)", fr.map(function () { return 1000 / 30; }), parts.length,
                   { type: "line", pointRadius: 0, borderDash: [6, 4], fill: false, stack: "budget" }));
    stackedBars(c[0], fr.map(frameLabel), sets, "ms");
  });

  // ---- per frame -------------------------------------------------------------------------
  var labels = F.map(frameLabel);
  if (F.length === 0) {
    ["time", "iterations", "loss", "gaussians", "energy", "unit-time"].forEach(function (n) { noData(n, "no frame was completed"); });
  } else {
    var modelled = F.some(function (f) { return f.accel_cycles > 0 || f.sm_ns > 0; });
    if (modelled) {
      var kernels = {};
      F.forEach(function (f) {
        for (var k in f.units || {}) if (k.indexOf("sm_ns_") === 0) kernels[k.slice(6)] = true;
      });
      var kn = Object.keys(kernels).sort();
      var sets = [ds("accelerator", F.map(function (f) { return f.accel_cycles / (mhz * 1e3); }), 0, { stack: "t" })];
      kn.forEach(function (k, i) {
        sets.push(ds("SM " + k, F.map(function (f) { return ((f.units || {})["sm_ns_" + k] || 0) * 1e-6; }), i + 1, { stack: "t" }));
      });
      // SM time no per-kernel counter covers (all of it when there are none): the bars add up to sm_ns.
      var rest = F.map(function (f) {
        var s = 0;
        kn.forEach(function (k) { s += (f.units || {})["sm_ns_" + k] || 0; });
        return Math.max(0, f.sm_ns - s) * 1e-6;
      });
      if (rest.some(function (v) { return v > 0; }))
        sets.push(ds(kn.length ? "SM other" : "SM kernels", rest, kn.length + 1, { stack: "t" }));
      stackedBars("time", labels, sets, "ms");
      stackedBars("energy", labels, [
        ds("accelerator", F.map(function (f) { return (f.energy_j - f.sm_energy_j) * 1e3; }), 0),
        ds("SM kernels", F.map(function (f) { return f.sm_energy_j * 1e3; }), 1)], "mJ");
      // Busy time per unit kind: the mean over its instances of their busy cycles in the frame
      // (frames[].activity), not the phases' end times.
      var kinds = [["re", "Rendering Engines"], ["wsu", "WSUs"], ["gmu", "GMUs"], ["stage", "Stage Buffer"],
                   ["pe", "Preprocessing Engines"], ["tree", "Merging Tree"], ["pose", "Pose Unit"]];
      var meanBusy = function (f, kind) {
        var s = 0, n = 0;
        for (var name in f.activity || {}) {
          var m = /^([a-z]+)(\d*)$/.exec(name);
          if (m && m[1] === kind) { s += (f.activity[name].busy_cycles || 0); ++n; }
        }
        return n ? s / n / (mhz * 1e3) : 0;
      };
      chart("unit-time", {
        type: "line",
        data: { labels: labels, datasets: kinds.map(function (k, i) {
          return ds(k[1], F.map(function (f) { return meanBusy(f, k[0]); }), i, { fill: false, pointRadius: 2 });
        }) },
        options: { scales: { y: { title: { display: true, text: "ms busy, mean per instance" } } } }
      });
    } else {
      noData("time", "no modelled time: the functional engine runs the golden model alone (use --engine platform)");
      noData("energy", "no modelled energy on the functional engine");
      noData("unit-time", "no units on the functional engine");
    }
    stackedBars("iterations", labels, [
      ds("tracking", F.map(function (f) { return f.tracking_iterations; }), 0),
      ds("keyframe re-tracking", F.map(function (f) { return f.refine_iterations; }), 1),
      ds("mapping", F.map(function (f) { return f.mapping_iterations; }), 2)]);
    chart("loss", {
      type: "line",
      data: { labels: labels, datasets: [ds("final loss of the frame", F.map(function (f) { return f.loss > 0 ? f.loss : null; }), 0, { pointRadius: 2 })] },
      options: { scales: { y: { type: "logarithmic" } } }
    });
    chart("gaussians", {
      type: "bar",
      data: { labels: labels, datasets: [
        ds("Gaussians in the map", F.map(function (f) { return f.gaussians; }), 0, { type: "line", yAxisID: "y", pointRadius: 2 }),
        ds("pruned in the frame", F.map(function (f) { return f.pruned; }), 1, { yAxisID: "y1" })] },
      options: { scales: { y: { position: "left", title: { display: true, text: "Gaussians" } },
                           y1: { position: "right", grid: { drawOnChartArea: false }, title: { display: true, text: "pruned" } } } }
    });
  }

  // ---- trajectory ------------------------------------------------------------------------
  var est = (D.trajectory && D.trajectory.estimate) || [], gt = (D.trajectory && D.trajectory.ground_truth) || [];
  if (est.length === 0) noData("trajectory", "no trajectory");
  else {
    var ref = gt.length ? gt : est;
    var variance = [0, 1, 2].map(function (a) {
      var m = 0; ref.forEach(function (p) { m += p[a]; }); m /= ref.length;
      var v = 0; ref.forEach(function (p) { v += (p[a] - m) * (p[a] - m); }); return v;
    });
    var axes = [0, 1, 2].sort(function (a, b) { return variance[b] - variance[a]; }).slice(0, 2).sort();
    var names = ["x", "y", "z"];
    var xy = function (p) { return { x: p[axes[0]], y: p[axes[1]] }; };
    var sets2 = [];
    if (gt.length) sets2.push(ds("ground truth", gt.map(xy), 2, { showLine: true, pointRadius: 1.5 }));
    sets2.push(ds(gt.length ? "estimate (aligned, SE(3))" : "estimate", est.map(xy), 0, { showLine: true, pointRadius: 1.5 }));
    // Equal scale on both axes (a view from above), the plot's shape between 0.6:1 and 3.5:1.
    var all = est.concat(gt).map(xy);
    var lo = function (k) { return Math.min.apply(null, all.map(function (p) { return p[k]; })); };
    var hi = function (k) { return Math.max.apply(null, all.map(function (p) { return p[k]; })); };
    var cx = (lo("x") + hi("x")) / 2, cy = (lo("y") + hi("y")) / 2;
    var sx = Math.max(1e-6, hi("x") - lo("x")) * 1.08, sy = Math.max(1e-6, hi("y") - lo("y")) * 1.08;
    var ratio = Math.min(3.5, Math.max(0.6, sx / sy));
    if (sx / sy > ratio) sy = sx / ratio; else sx = sy * ratio;
    chart("trajectory", {
      type: "scatter", data: { datasets: sets2 },
      options: { aspectRatio: ratio,
                 scales: { x: { min: cx - sx / 2, max: cx + sx / 2, title: { display: true, text: names[axes[0]] + " (m)" } },
                           y: { min: cy - sy / 2, max: cy + sy / 2, title: { display: true, text: names[axes[1]] + " (m)" } } } }
    });
    document.getElementById("trajectory-note").textContent = "Camera centres projected on the " + names[axes[0]] + names[axes[1]] +
      " plane (the two axes along which the " + (gt.length ? "ground truth" : "estimate") + " moves most)" +
      (gt.length ? "; ATE RMSE " + fmt(S.ate_rmse_m * 100) + " cm." : "; the sequence has no ground truth.");
  }

  // ---- renders ---------------------------------------------------------------------------
  var rb = document.getElementById("renders");
  var RD = D.renders || [];
  if (RD.length === 0) rb.appendChild(el("p", { class: "empty" }, "no evaluated frame (the run has no ground-truth frames on its evaluation grid or stopped before one)"));
  RD.forEach(function (r) {
    var fig = el("figure");
    fig.appendChild(el("img", { src: r.src, alt: "frame " + r.frame }));
    fig.appendChild(el("figcaption", null, "frame " + r.frame + " · PSNR " + fmt(r.psnr) + " dB · SSIM " + fmt(r.ssim)));
    rb.appendChild(fig);
  });

  // ---- units -----------------------------------------------------------------------------
  if (!U) {
    ["utilisation", "stalls", "traffic"].forEach(function (n) { noData(n, "no units on the functional engine (use --engine platform)"); });
    document.getElementById("memory-table").appendChild(el("tr", null, "no memory system on the functional engine"));
  } else {
    var totalNs = (U.modelled_seconds || 0) * 1e9, totalCycles = U.cycles_total || 1;
    var cyc = function (c) { return c / (mhz * 1e3); };  // cycles -> ms
    var inst = [];  // [label, utilisation, bytes]
    var add = function (prefix, arr, util, bytes) {
      (Array.isArray(arr) ? arr : arr ? [arr] : []).forEach(function (u, i) {
        inst.push([Array.isArray(arr) ? prefix + i : prefix, util(u), bytes(u)]);
      });
    };
    add("RE", U.re, function (u) { return u.utilisation; }, function (u) { return u.bytes; });
    add("WSU", U.wsu, function (u) { return totalNs ? u.busy_ns / totalNs : 0; }, function (u) { return u.bytes; });
    add("GMU", U.gmu, function (u) { return u.utilisation; }, function (u) { return u.bytes; });
    add("stage buffer", U.stage_buffer, function (u) { return u.busy_cycles / totalCycles; }, function (u) { return u.bytes; });
    add("PE", U.pe, function (u) { return u.utilisation; }, function (u) { return u.bytes; });
    add("merging tree", U.merging_tree, function (u) { return u.busy_cycles / totalCycles; }, function (u) { return u.bytes; });
    add("pose unit", U.pose_unit, function (u) { return u.busy_cycles / totalCycles; }, function (u) { return u.bytes; });
    var il = inst.map(function (x) { return x[0]; });
    chart("utilisation", {
      type: "bar", data: { labels: il, datasets: [ds("busy / simulated time (%)", inst.map(function (x) { return 100 * (x[1] || 0); }), 0)] },
      options: { scales: { x: { ticks: { autoSkip: false, maxRotation: 90, minRotation: 90, font: { size: 9 } } },
                           y: { max: 100, title: { display: true, text: "%" } } } }
    });
    chart("traffic", {
      type: "bar", data: { labels: il, datasets: [ds("bytes (MB)", inst.map(function (x) { return (x[2] || 0) / 1e6; }), 2)] },
      options: { scales: { x: { ticks: { autoSkip: false, maxRotation: 90, minRotation: 90, font: { size: 9 } } },
                           y: { type: "logarithmic", title: { display: true, text: "MB" } } } }
    });
    var sl = [], mem = [], merge = [], idle = [], queue = [];
    (U.re || []).forEach(function (u, i) {
      sl.push("RE" + i); mem.push(cyc(u.memory_stall_cycles || 0)); merge.push(cyc(u.merge_stall_cycles || 0));
      idle.push(cyc(u.idle_cycles || 0)); queue.push(((u.grad_queue || {}).write_stall_ns || 0) * 1e-6);
    });
    (U.pe || []).forEach(function (u, i) {
      sl.push("PE" + i); mem.push(cyc(u.memory_stall_cycles || 0)); merge.push(0); idle.push(0);
      queue.push(((u.queue || {}).write_stall_ns || 0) * 1e-6);
    });
    if (U.stage_buffer) { sl.push("stage buffer"); mem.push(cyc(U.stage_buffer.stall_cycles || 0)); merge.push(0); idle.push(0); queue.push(0); }
    stackedBars("stalls", sl, [ds("waiting for memory", mem, 1), ds("waiting for the merge", merge, 3),
                               ds("blocked on a full FIFO", queue, 4), ds("idle (RE: no subtile)", idle, 7)], "ms", true);
    var gsc = U.gaussian_sharing_cache || {};
    document.getElementById("units-note").textContent = "Over the whole run: " + fmt(U.iterations) + " accelerator iterations, " +
      fmt(U.modelled_seconds * 1e3) + " ms on the units; Gaussian Sharing Cache hit rate " + pct(gsc.hit_rate || 0) +
      "; gradient merging by " + ((U.gradient_merging || {}).mode || "?") + ".";
    var M = R.memory || {}, l2 = M.l2 || {}, dr = M.dram || {};
    var mt = document.getElementById("memory-table");
    [["L2 hit rate", pct(l2.hit_rate || 0)], ["L2 requests", fmt(l2.requests)],
     ["L2 atomic operations / conflicts", fmt(l2.atomic_ops) + " / " + fmt(l2.atomic_conflicts)],
     ["DRAM model", dr.model || "—"], ["DRAM read / written (MB)", fmt((dr.bytes_read || 0) / 1e6) + " / " + fmt((dr.bytes_written || 0) / 1e6)],
     ["DRAM bus utilisation", pct(dr.bus_utilization || 0)], ["DRAM row-buffer hit rate", pct(dr.row_hit_rate || 0)]
    ].forEach(function (r) {
      var tr = el("tr"); tr.appendChild(el("td", null, r[0])); tr.appendChild(el("td", { class: "num" }, r[1])); mt.appendChild(tr);
    });
  }

  // ---- snapshot: heat map and Gantt chart ------------------------------------------------
  var SN = D.snapshot;
  var heat = document.getElementById("heat");
  if (!SN || !SN.heatmap) {
    heat.appendChild(el("p", { class: "empty" }, S.hw === "edge-gpu"
      ? "no snapshot: with --hw edge-gpu the SM stand-in renders, the Rendering Engines are idle"
      : "no snapshot: the run ended before its second frame's first tracking iteration"));
  } else {
    heat.appendChild(el("img", { class: "map", src: SN.heatmap, alt: "fragments visited per pixel" }));
    var cb = el("div", { class: "colorbar" });
    cb.appendChild(el("div", null, "fragments visited per pixel"));
    cb.appendChild(el("img", { src: SN.colorbar, alt: "colour scale" }));
    var ends = el("div", { class: "ends" });
    ends.appendChild(el("span", null, "0"));
    ends.appendChild(el("span", null, fmt(SN.visited_max)));
    cb.appendChild(ends);
    heat.appendChild(cb);
    document.getElementById("heat-note").textContent = "Frame " + SN.frame + ", first tracking iteration, rendered at " + SN.width + "×" +
      SN.height + ": every pixel's count of tile-list entries examined (up to early termination); mean " + fmt(SN.visited_mean) +
      ", max " + fmt(SN.visited_max) + ".";
  }
  if (!SN || !SN.schedule || SN.schedule.length === 0) {
    noData("gantt", SN ? "no subtile schedule: the functional engine has no units (use --engine platform)"
                       : S.hw === "edge-gpu" ? "no subtile schedule: with --hw edge-gpu the Rendering Engines are idle" : "no snapshot");
  } else {
    var reLabels = [];
    for (var r = 0; r < SN.re_count; ++r) reLabels.push("RE " + r);
    var fwd = [], bp = [], wait = [];
    SN.schedule.forEach(function (e) {
      var y = "RE " + e[0];
      fwd.push({ x: [e[2], e[3]], y: y, subtile: e[1] });
      if (e[4] > e[3]) bp.push({ x: [e[3], e[4]], y: y, subtile: e[1] });
      if (e[5] > e[4]) wait.push({ x: [e[4], e[5]], y: y, subtile: e[1] });
    });
    var bar = { grouped: false, barPercentage: 0.85, categoryPercentage: 1.0 };
    var gsets = [ds("forward (Step 3)", fwd, 0, bar)];
    if (bp.length) gsets.push(ds("rendering BP (Step 4)", bp, 1, bar));
    if (wait.length) gsets.push(ds("waiting for the GMU / atomics", wait, 3, bar));
    chart("gantt", {
      type: "bar", data: { labels: reLabels, datasets: gsets },
      options: { indexAxis: "y", scales: { x: { type: "linear", min: 0, title: { display: true, text: "ns from the iteration's start" } } },
                 plugins: { tooltip: { callbacks: { label: function (c) {
                   var p = c.raw; return c.dataset.label + ": subtile " + p.subtile + ", " + fmt(p.x[0]) + "–" + fmt(p.x[1]) + " ns"; } } } } }
    });
    document.getElementById("gantt-note").textContent = "Frame " + SN.frame + ", first tracking iteration: " + fmt(SN.duration_ns / 1e3) +
      " µs on the units, " + fmt(SN.schedule_total) + " subtiles over " + SN.re_count + " Rendering Engines" +
      (SN.schedule.length < SN.schedule_total ? " (the first " + SN.schedule.length + " drawn)" : "") + ".";
  }

  // ---- configuration -----------------------------------------------------------------------
  var cfgBox = document.getElementById("cfg");
  (function flat(o, prefix) {
    Object.keys(o).sort().forEach(function (k) {
      var v = o[k], key = prefix ? prefix + "." + k : k;
      if (v && typeof v === "object" && !Array.isArray(v)) flat(v, key);
      else cfgBox.appendChild(el("div", null, key + ": " + JSON.stringify(v)));
    });
  })(cfg, "");

  document.body.dataset.status = "ready";
})();
