// dcalnet dashboard: receives decimated buckets (min/max per bucket, in time order) over the /live
// WebSocket and draws them against plant time with uPlot. Read-only: it sends nothing but the
// WebSocket handshake and GETs of /api/window.
"use strict";
(function () {
  const PANELS = [
    { group: "q", title: "Joint positions q (measured and true) vs desired q_d [rad]" },
    { group: "e", title: "Position error e = q − q_d, true state [rad]" },
    { group: "ev", title: "Velocity error e_v = q̇ − q̇_d, true state [rad/s]" },
    { group: "theta", title: "Θ̂ (estimate) vs Θ(t) (true)" },
    { group: "V", title: "Lyapunov function V" },
    { group: "pe", title: "PE index λmin(∫WᵀW)" },
    { group: "theta_err", title: "|Θ̃| and dwell drift" },
    { group: "tau", title: "Torques [N·m]" },
    { group: "latency", title: "Loop latency (state → command) [µs]" },
    { group: "payload", title: "Payload m_L [kg]" },
  ];
  const COLORS = ["#1976d2", "#d32f2f", "#388e3c", "#f57c00", "#7b1fa2", "#0097a7", "#5d4037", "#c2185b", "#455a64", "#afb42b"];
  const MAX_POINTS = 12000; // per series, 2 per 10 ms bucket: the last 60 s (the server keeps more)
  const DRAW_BUCKETS = 560; // per chart: re-decimated to the chart's width (560 px), min/max kept
  // Drawing follows the data: a frame is drawn when new buckets arrived (the server pushes ~30 Hz),
  // at most every DRAW_MS; nothing is redrawn without new data. The state panels (tables,
  // histogram: innerHTML) are rendered at most every STATE_MS — the charts are what moves.
  const DRAW_MS = 50;
  const STATE_MS = 200;

  const series = new Map(); // id -> {name, group, label, unit, t: [], v: []}
  const charts = new Map(); // group -> {plot, ids, el}
  const delays = [];
  let hellos = 0, latestT = 0, paused = false, dirty = true, lastState = null, whole = null, fineWidth = 0.01;
  let stampNs = 0, drawnStampNs = 0, lastDraw = 0, drawTimer = null, stateNew = false, lastRender = 0;

  const $ = (id) => document.getElementById(id);
  const fmt = (x, p = 6) => (x === null || x === undefined || Number.isNaN(x) ? "–" : Number(x).toPrecision(p));

  if (window.DCALNET_MISSING) {
    $("missing").hidden = false;
    $("missing").textContent = window.DCALNET_MISSING.join("; ");
  }

  function defineSeries(defs) {
    for (const d of defs) if (!series.has(d.id)) series.set(d.id, { ...d, t: [], v: [] });
    for (const p of PANELS) {
      const ids = [...series.values()].filter((s) => s.group === p.group).map((s) => s.id);
      const c = charts.get(p.group);
      if (ids.length && (!c || c.ids.join() !== ids.join())) makeChart(p, ids);
    }
  }

  function makeChart(p, ids) {
    let c = charts.get(p.group);
    if (!c) {
      const el = document.createElement("div");
      el.className = "panel";
      el.id = "panel-" + p.group;
      el.innerHTML = `<h3>${p.title}</h3>`;
      $("charts").appendChild(el);
      c = { el };
      charts.set(p.group, c);
    }
    if (c.plot) c.plot.destroy();
    c.ids = ids;
    if (typeof uPlot === "undefined") return;
    const opts = {
      width: 560, height: 200,
      scales: { x: { time: false } },
      axes: [{ label: "plant time [s]" }, { size: 70 }],
      series: [{ label: "t" }].concat(ids.map((id, i) => ({
        // Θ̂i and Θi share a colour (the true one dashed)
        label: series.get(id).label, stroke: COLORS[colorIndex(p.group, series.get(id).name, i) % COLORS.length], width: 1, spanGaps: true,
        dash: series.get(id).name.startsWith("theta") && !series.get(id).name.startsWith("theta_hat") ? [6, 3] : undefined,
      }))),
      legend: { live: false },
    };
    c.plot = new uPlot(opts, [[]].concat(ids.map(() => [])), c.el);
  }

  function colorIndex(group, name, i) {
    const m = /(\d+)$/.exec(name);
    return group === "theta" && m ? Number(m[1]) - 1 : i;
  }

  function append(id, buckets) {
    const s = series.get(id);
    if (!s) return;
    for (const b of buckets) {
      // [t1, v1, t2, v2]: the bucket's min and max samples in time order
      push(s, b[0], b[1]);
      if (b[2] !== b[0] || b[3] !== b[1]) push(s, b[2], b[3]);
    }
    const extra = s.t.length - MAX_POINTS;
    if (extra > 0) { s.t.splice(0, extra); s.v.splice(0, extra); }
  }
  function push(s, t, v) {
    const n = s.t.length;
    if (n && t < s.t[n - 1]) { // rare: late bucket; keep the arrays sorted
      let i = n - 1;
      while (i > 0 && s.t[i - 1] > t) i--;
      s.t.splice(i, 0, t); s.v.splice(i, 0, v);
      return;
    }
    s.t.push(t); s.v.push(v);
  }

  function windowSpan() {
    const w = $("window").value;
    return w === "all" ? null : Number(w);
  }

  // Re-decimates the points of each series in [t0, t1] onto one grid of DRAW_BUCKETS buckets
  // (2 x values per bucket), keeping min and max in time order, so all lines share one x array.
  function build(ids, src, t0, t1) {
    const W = (t1 - t0) / DRAW_BUCKETS || 1e-3;
    const xs = new Array(2 * DRAW_BUCKETS);
    for (let j = 0; j < DRAW_BUCKETS; j++) { xs[2 * j] = t0 + j * W; xs[2 * j + 1] = t0 + (j + 0.5) * W; }
    const ys = ids.map((id) => {
      const s = src(id), y = new Array(2 * DRAW_BUCKETS).fill(null);
      if (!s) return y;
      const mn = new Array(DRAW_BUCKETS), mx = new Array(DRAW_BUCKETS), tmn = [], tmx = [];
      for (let k = lowerBound(s.t, t0); k < s.t.length; k++) {
        const t = s.t[k], v = s.v[k];
        if (t > t1) break; // (sorted: see push)
        if (v === null) continue;
        const j = Math.min(DRAW_BUCKETS - 1, Math.floor((t - t0) / W));
        if (mn[j] === undefined || v < mn[j]) { mn[j] = v; tmn[j] = t; }
        if (mx[j] === undefined || v > mx[j]) { mx[j] = v; tmx[j] = t; }
      }
      for (let j = 0; j < DRAW_BUCKETS; j++) {
        if (mn[j] === undefined) continue;
        const first = tmn[j] <= tmx[j];
        y[2 * j] = first ? mn[j] : mx[j];
        y[2 * j + 1] = first ? mx[j] : mn[j];
      }
      return y;
    });
    return [xs].concat(ys);
  }

  function lowerBound(a, x) { // first index with a[i] >= x
    let lo = 0, hi = a.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (a[mid] < x) lo = mid + 1; else hi = mid; }
    return lo;
  }

  function visible() {
    const span = windowSpan();
    if (span === null && whole) return { t0: whole.t_from, t1: Math.max(whole.t_to, whole.t_from + 1e-3), src: (id) => whole.byId.get(id) };
    const t1 = latestT, t0 = Math.max(0, t1 - (span || 10));
    return { t0, t1: Math.max(t1, t0 + 1e-3), src: (id) => series.get(id) };
  }

  function scheduleDraw() {
    if (drawTimer !== null || paused) return;
    drawTimer = setTimeout(() => { drawTimer = null; draw(); }, Math.max(0, lastDraw + DRAW_MS - performance.now()));
  }

  function draw() {
    if (paused || !dirty) return;
    dirty = false;
    lastDraw = performance.now();
    const v = visible();
    for (const [, c] of charts) {
      if (!c.plot) continue;
      c.plot.setData(build(c.ids, v.src, v.t0, v.t1));
    }
    // sample-to-screen delay: now − the newest drawn state's write stamp (same host's clock),
    // once per state drawn (a redraw of the same data is no new sample on the screen)
    if (stampNs && stampNs !== drawnStampNs && delays.length < 100000) delays.push(Date.now() - stampNs / 1e6);
    drawnStampNs = stampNs;
  }

  function renderPending() {
    if (paused || !stateNew || !lastState) return;
    stateNew = false;
    lastRender = performance.now();
    renderState(lastState);
  }

  function renderState(st) {
    lastState = st;
    const ex = st.experiment || {};
    const info = st.info || {};
    $("experiment").textContent = [info.experiment || "", ex.scenario || "", ex.law || (st.last && st.last.law) || "", ex.command || ""]
      .filter(Boolean).join(" · ") || "waiting for a run";
    $("clock").textContent = "t = " + fmt(st.t, 5) + " s";
    // last values: the page's own readout of the final state
    const last = st.last || {};
    const rows = [];
    (last.theta_hat || []).forEach((x, i) => rows.push([`Θ̂${i + 1}`, `<span id="theta-hat-${i}" class="num">${fmt(x)}</span>`]));
    (last.theta || []).forEach((x, i) => rows.push([`Θ${i + 1}`, `<span id="theta-${i}">${fmt(x)}</span>`]));
    if (last.theta_error_norm !== undefined) rows.push(["|Θ̃|", fmt(last.theta_error_norm)]);
    if (last.V !== undefined) rows.push(["V", fmt(last.V)]);
    if (last.pe_index !== undefined) rows.push(["PE index", fmt(last.pe_index)]);
    (last.e || []).forEach((x, i) => rows.push([`e${i + 1}`, fmt(x)]));
    const sat = st.saturation;
    if (sat) rows.push(["time saturated", `<span id="saturated">${fmt(sat.time_s, 4)} s (${fmt(100 * sat.fraction, 3)} % of ${sat.applied_steps} steps; limit ${sat.limit.map((x) => fmt(x, 4)).join(", ")} N·m)</span>`]);
    else rows.push(["time saturated", "no torque limit (arm.torque_limit: [])"]);
    $("last").tBodies[0].innerHTML = rows.map((r) => `<tr><td>${r[0]}</td><td>${r[1]}</td></tr>`).join("");
    // alarms
    const al = st.alarms || { mask: 0, log: [] };
    $("alarm-now").className = al.mask ? "alarm" : "ok";
    $("alarm-now").textContent = al.mask ? `0x${al.mask.toString(16)} ${al.text || ""}` : "none";
    $("alarms").innerHTML = (al.log || []).map((a) => `<li>t = ${fmt(a.t, 5)} s: ${escapeHtml(a.text || "bits 0x" + a.bits.toString(16))}</li>`).join("");
    // latency
    const lat = st.latency || {};
    $("latency").textContent = lat.n ? `p50 ${fmt(lat.p50_us, 4)} µs · p90 ${fmt(lat.p90_us, 4)} · p99 ${fmt(lat.p99_us, 4)} · max ${fmt(lat.max_us, 4)} (last ${lat.window} of ${lat.n} steps)` : "no commands seen yet";
    if (lat.histogram) {
      const c = lat.histogram.counts, m = Math.max(1, ...c);
      $("histogram").innerHTML = c.map((n, i) => `<div title="${i === 0 ? "<" + lat.histogram.edges_us[0] : fmt(lat.histogram.edges_us[i - 1], 3)} µs: ${n}" style="height:${(100 * n) / m}%"></div>`).join("");
    }
    // counters: lost / late / rejected commands (services' counters) and link statistics
    const crow = [];
    for (const [svc, s] of Object.entries(st.services || {}))
      for (const [k, v] of Object.entries(s.counters || {})) if (typeof v === "number") crow.push([`${svc}.${k}`, v]);
    for (const [name, l] of Object.entries(st.links || {}))
      crow.push([`link ${name}`, `delivered ${l.delivered} · lost ${l.lost} · dup ${l.duplicated} · reord ${l.reordered}`]);
    if (st.server && st.server.dropped_messages) crow.push(["viewer: dropped for slow clients", st.server.dropped_messages]);
    $("counters").tBodies[0].innerHTML = crow.map((r) => `<tr><td>${escapeHtml(r[0])}</td><td>${escapeHtml(String(r[1]))}</td></tr>`).join("");
    // services
    const now = Math.max(0, ...Object.values(st.services || {}).map((s) => s.last_seen_s || 0));
    const placed = info.processes || {};
    $("services").tBodies[0].innerHTML = Object.entries(st.services || {}).map(([name, s]) => {
      const p = placed[name] || {};
      const vendor = s.vendor || p.backend || "?";
      const mism = s.vendor && p.backend && s.vendor !== p.backend ? ` (placed: ${escapeHtml(p.backend)})` : "";
      return `<tr><td>${escapeHtml(name)}</td><td class="state-${s.state}">${s.state}</td><td>${escapeHtml(p.host || "?")}</td><td>${escapeHtml(vendor)}${mism}</td><td>${s.pid}</td><td>${fmt(s.t, 4)}</td><td>${fmt(now - s.last_seen_s, 2)} s ago</td></tr>`;
    }).join("");
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  }

  async function fetchWhole() {
    if (windowSpan() !== null || paused) return;
    const r = await fetch(`/api/window?from=0&to=${latestT}&max=2000`);
    const w = await r.json();
    const byId = new Map();
    for (const s of w.series) {
      const pts = { t: [], v: [] };
      for (const b of s.b) { pts.t.push(b[0], b[2]); pts.v.push(b[1], b[3]); }
      byId.set(s.id, pts);
    }
    whole = { t_from: w.t_from, t_to: w.t_to, byId };
    dirty = true;
    scheduleDraw();
  }

  function connect() {
    const ws = new WebSocket(`ws://${location.host}/live`);
    ws.onopen = () => { $("conn").textContent = "live"; $("conn").className = "badge live"; };
    ws.onclose = () => {
      $("conn").textContent = "disconnected (retrying)"; $("conn").className = "badge down";
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      if (m.type === "hello") {
        hellos++;
        series.clear();
        fineWidth = m.fine_width || fineWidth;
        defineSeries(m.window.series);
        for (const s of m.window.series) append(s.id, s.b);
        latestT = m.window.t_to;
        renderState(m.state);
        stampNs = (m.state.last && m.state.last.stamp_ns) || 0;
        dirty = true;
      } else if (m.type === "update") {
        if (m.series) defineSeries(m.series);
        let fresh = false;
        for (const [id, b] of Object.entries(m.data)) { append(Number(id), b); fresh = fresh || b.length > 0; }
        if (m.t < latestT - 1) for (const s of series.values()) { s.t = []; s.v = []; } // a new run
        fresh = fresh || m.t !== latestT;
        latestT = m.t;
        if (m.state) { lastState = m.state; stateNew = true; }
        if (m.stamp_ns) stampNs = m.stamp_ns;
        if (fresh || m.series) dirty = true;
        if (stateNew && performance.now() - lastRender >= STATE_MS) renderPending();
      }
      scheduleDraw();
    };
  }

  $("pause").onclick = () => {
    paused = !paused;
    $("pause").textContent = paused ? "Resume" : "Pause";
    $("conn").textContent = paused ? "paused (buffering)" : "live";
    $("conn").className = "badge " + (paused ? "paused" : "live");
    if (!paused) { dirty = true; stateNew = true; renderPending(); scheduleDraw(); }
  };
  $("window").onchange = () => { whole = null; dirty = true; scheduleDraw(); fetchWhole(); };
  $("csv").onclick = () => {
    // what is shown: every received point of every drawn series inside the visible window
    const v = visible();
    const lines = ["series,label,plant_time_s,value"];
    for (const [, c] of charts)
      for (const id of c.ids) {
        const s = v.src(id), d = series.get(id);
        if (!s) continue;
        for (let k = 0; k < s.t.length; k++)
          if (s.t[k] >= v.t0 && s.t[k] <= v.t1 && s.v[k] !== null) lines.push(`${d.name},"${d.label}",${s.t[k]},${s.v[k]}`);
      }
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([lines.join("\n") + "\n"], { type: "text/csv" }));
    a.download = `dcalnet-${v.t0.toFixed(3)}-${v.t1.toFixed(3)}.csv`;
    a.click();
    window.dcalnetLastCsv = lines; // for tests
  };

  setInterval(renderPending, STATE_MS); // the newest state once the updates stop (end of run)
  setInterval(fetchWhole, 1000);
  window.dcalnet = { series, charts, state: () => lastState, latest: () => latestT, hellos: () => hellos, delays };
  connect();
})();
