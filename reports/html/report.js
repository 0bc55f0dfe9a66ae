// Renders the "tihdp-report" v1 document (SCHEMA.md) found in the script element #report-data, with
// Vega-Lite charts (vega-embed). Every chart container has data-chart="NAME"; when all charts are
// settled, window.__tihdpReport = {charts: {NAME: vega.View}, errors: [...]} and
// document.body.dataset.rendered = "true". A missing or empty section shows a "not run" note.
(function () {
  "use strict";
  const charts = {}, errors = [], pending = [];
  const root = document.getElementById("report");
  const toc = document.getElementById("toc");
  // Object colours (an object and its goal share one); grey is "no target".
  const PALETTE = ["#4e79a7", "#f28e2b", "#e15759", "#59a14f", "#b07aa1", "#edc948", "#76b7b2",
                   "#ff9da7", "#9c755f", "#17becf", "#bcbd22", "#8c564b"];
  const NONE_COLOUR = "#a3acb8";
  const CONFIG = {
    font: "system-ui, -apple-system, Segoe UI, Roboto, DejaVu Sans, sans-serif",
    axis: { labelFontSize: 11, titleFontSize: 12, titleFontWeight: 500, gridColor: "#eceff3" },
    legend: { labelFontSize: 11, titleFontSize: 12, titleFontWeight: 600 },
    title: { fontSize: 13, fontWeight: 600, anchor: "start", offset: 8 },
    header: { labelFontSize: 12, titleFontSize: 12 },
    view: { stroke: "#dde2e8" },
    concat: { spacing: 24 },
  };

  // ---------------------------------------------------------------- helpers
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null || v === false) continue;
      if (k === "class") e.className = v; else if (k === "html") e.innerHTML = v;
      else e.setAttribute(k, v === true ? "" : String(v));
    }
    for (const c of kids.flat()) if (c !== null && c !== undefined) e.append(c instanceof Node ? c : String(c));
    return e;
  }
  const isNum = (v) => typeof v === "number" && Number.isFinite(v);
  const fmt = (v, d = 3) => (isNum(v) ? v.toFixed(d) : "–");
  const arr = (v) => (Array.isArray(v) ? v : []);
  const label = (s, t) => `${s} · ${t}`;
  const errText = (e) => (e && (e.stack || e.message)) ? String(e.message || e) : String(e);

  function section(key, title, caption, short) {
    const sec = el("section", { class: "report", id: "sec-" + key, "data-section": key }, el("h2", {}, title));
    if (caption) sec.append(el("p", { class: "caption" }, caption));
    root.append(sec);
    toc.append(el("a", { href: "#sec-" + key }, short || title));
    return sec;
  }
  function notRun(parent, key, what) {
    if (parent.dataset.section === key) parent.querySelectorAll(":scope > p.caption").forEach((c) => c.remove());
    parent.append(el("p", { class: "not-run", "data-not-run": key }, `Not run: ${what}.`));
  }
  function fail(where, name, e) {
    const msg = `${name}: ${errText(e)}`;
    errors.push(msg);
    where.append(el("div", { class: "chart-error" }, "Chart failed to render — " + msg));
  }
  // Vega-Lite names datasets and marks after a unit's "name": a name used twice (the same layer
  // in several concatenated panels) makes every panel draw the last one's data. Suffix repeats.
  function uniqueNames(spec) {
    const seen = {};
    (function visit(s) {
      if (!s || typeof s !== "object") return;
      if (typeof s.name === "string" && (s.mark || s.layer)) {
        seen[s.name] = (seen[s.name] || 0) + 1;
        if (seen[s.name] > 1) s.name = `${s.name}_${seen[s.name]}`;
      }
      for (const k of ["layer", "concat", "hconcat", "vconcat"]) if (Array.isArray(s[k])) s[k].forEach(visit);
      if (s.spec) visit(s.spec);
    })(spec);
    return spec;
  }
  // Adds a chart container and renders spec() into it; failures are shown and collected.
  function chart(parent, name, spec) {
    const div = el("div", { class: "chart", "data-chart": name });
    parent.append(div);
    try {
      const s = uniqueNames(Object.assign({ $schema: "https://vega.github.io/schema/vega-lite/v6.json" }, spec()));
      s.config = Object.assign({}, CONFIG, s.config || {});
      pending.push(vegaEmbed(div, s, { renderer: "svg", actions: false })
        .then((r) => { charts[name] = r.view; }, (e) => fail(div, name, e)));
    } catch (e) {
      fail(div, name, e);
    }
    return div;
  }
  function table(parent, columns, rows, rowClass) {
    const t = el("table", { class: "data" },
      el("thead", {}, el("tr", {}, columns.map((c) => el("th", { class: c.cls }, c.title)))),
      el("tbody", {}, rows.map((r) => el("tr", { class: rowClass ? rowClass(r) : null },
        columns.map((c) => { const v = c.get(r); return el("td", { class: c.cls }, v instanceof Node ? v : v); })))));
    parent.append(t);
    return t;
  }
  const badge = (text, cls) => el("span", { class: "badge " + cls }, text);
  const guarded = (parent, key, fn) => { try { fn(); } catch (e) { fail(parent, key, e); } };

  // Arena geometry shared by the trajectory panels, the replay and the worst case.
  function objectScale(objects) {
    const domain = objects.map((o) => objName(o)).concat(["no target"]);
    const range = objects.map((o, i) => PALETTE[i % PALETTE.length]).concat([NONE_COLOUR]);
    return { domain, range };
  }
  function objName(o) { return `object ${o.object}` + (o.label ? ` (${o.label})` : ""); }
  // Point size (px²) of a disc of radius rM metres, drawn at least minPx pixels in radius.
  const area = (rM, pxPerM, minPx = 5) => Math.PI * Math.pow(Math.max(rM * pxPerM, minPx), 2);
  function xy(h, title) {
    const sc = { domain: [-h, h], nice: false, zero: false };
    return { x: { type: "quantitative", scale: sc, title: title ? "x (m)" : null },
             y: { type: "quantitative", scale: sc, title: title ? "y (m)" : null } };
  }
  function pos(h, xf, yf, titles) {
    const a = xy(h, titles);
    return { x: Object.assign({ field: xf }, a.x), y: Object.assign({ field: yf }, a.y) };
  }
  // Layers for the arena border, the goal rings and (optional) object discs with weight labels.
  function arenaLayers(g, pxPerM, colour, objectsNow) {
    const h = g.h, layers = [];
    layers.push({ name: "opt_border", data: { values: [{ x: -h, y: -h, x2: h, y2: h }] },
      mark: { type: "rect", fill: null, stroke: "#8a94a3", strokeWidth: 1.5 },
      encoding: Object.assign(pos(h, "x", "y", true), { x2: { field: "x2" }, y2: { field: "y2" } }) });
    layers.push({ name: "goals", data: { values: g.goals },
      mark: { type: "point", shape: "circle", filled: false, strokeWidth: 2.5, opacity: 1 },
      encoding: Object.assign(pos(h, "goal_x", "goal_y"), {
        color: { field: "name", type: "nominal", scale: colour, title: "object / target" },
        size: { value: area(Math.max(g.goalR, g.objR * 1.25), pxPerM, 8) },
        tooltip: [{ field: "name", title: "goal of" }, { field: "goal_x", title: "x (m)" }, { field: "goal_y", title: "y (m)" }] }) });
    if (objectsNow) {
      layers.push({ name: "objects", data: { values: objectsNow }, mark: { type: "point", shape: "circle", filled: true, opacity: 0.95, stroke: "#2b3340", strokeWidth: 1 },
        encoding: Object.assign(pos(h, "x", "y"), { color: { field: "name", type: "nominal", scale: colour, title: "object / target" },
          size: { value: area(g.objR, pxPerM, 6.5) }, tooltip: [{ field: "name" }, { field: "x", title: "x (m)" }, { field: "y", title: "y (m)" }] }) });
      layers.push({ name: "object_labels", data: { values: objectsNow }, mark: { type: "text", fontSize: 10, fontWeight: 700, fill: "#fff", baseline: "middle" },
        encoding: Object.assign(pos(h, "x", "y"), { text: { field: "label" } }) });
    }
    return layers;
  }

  // ---------------------------------------------------------------- sections
  function renderMeta(doc) {
    const m = doc.meta || {};
    const meta = document.getElementById("meta");
    meta.textContent = "";
    meta.append(`generated ${m.generated_utc || "?"} · ${m.tool_version || ""} · episodes ${m.episodes ?? "–"} · seed ${m.seed ?? "–"} · `,
      el("code", {}, m.command || ""));
  }

  function renderVerdict(doc) {
    const v = doc.verdict || {};
    const sec = section("verdict", "Verdict");
    const ok = v.overall === "pass";
    const box = el("div", { class: "verdict" },
      el("div", { class: "overall " + (ok ? "pass" : "fail"), "data-verdict": v.overall || "unknown" },
        ok ? "PASS" : "FAIL", el("small", {}, `exit code ${v.exit_code ?? "–"}`)));
    for (const g of arr(v.gates)) {
      const gok = g.verdict === "pass";
      box.append(el("div", { class: "gate " + (gok ? "pass" : "fail"), "data-gate": g.name },
        el("b", {}, g.name), badge(g.verdict || "?", gok ? "pass" : "fail"), el("span", { class: "summary" }, g.summary || "")));
    }
    sec.append(box);
  }

  function renderTable(doc) {
    const t = doc.table;
    const sec = section("table", "Table III — COR and TOCR per scenario and team",
      "COR: share of the transportable objects delivered per episode (mean, 95 % Student-t interval). " +
      "TOCR: share of episodes with every transportable object delivered (Wilson 95 % interval). " +
      "T: completion time of the completed episodes in s. Bold: best COR without the ceiling team.", "Table III");
    const cells = arr(t && t.cells);
    if (!cells.length) return notRun(sec, "table", "no evaluation cells in this report");
    const scenarios = arr(t.scenarios).length ? t.scenarios : [...new Set(cells.map((c) => c.scenario))];
    const teams = arr(t.teams).length ? t.teams : [...new Set(cells.map((c) => c.team))];
    const ceiling = t.ceiling_team || null;
    const cell = (s, tm) => cells.find((c) => c.scenario === s && c.team === tm);
    const hasT = Object.fromEntries(teams.map((tm) => [tm, cells.some((c) => c.team === tm && c.completion_s)]));
    const metric = (m, d) => (m && isNum(m.mean)) ? [fmt(m.mean, d), el("div", { class: "ci" }, `[${fmt(m.lo, d)}, ${fmt(m.hi, d)}]`)] : "–";
    const head1 = el("tr", {}, el("th", { rowspan: 2, class: "left" }, "scenario"));
    const head2 = el("tr", {});
    for (const tm of teams) {
      const cls = tm === ceiling ? "ceiling" : null, n = hasT[tm] ? 3 : 2;
      head1.append(el("th", { colspan: n, class: (cls || "") + " team", "data-team": tm }, tm, tm === ceiling ? " (ceiling)" : ""));
      head2.append(el("th", { class: cls }, "COR"), el("th", { class: cls }, "TOCR"));
      if (hasT[tm]) head2.append(el("th", { class: cls }, "T (s)"));
    }
    const body = el("tbody", {});
    for (const s of scenarios) {
      const best = Math.max(...teams.filter((tm) => tm !== ceiling).map((tm) => {
        const c = cell(s, tm); return c && c.applicable && c.cor && isNum(c.cor.mean) ? c.cor.mean : -Infinity; }));
      const tr = el("tr", { "data-scenario": s }, el("td", { class: "left" }, s));
      for (const tm of teams) {
        const c = cell(s, tm), cls = tm === ceiling ? "ceiling" : "";
        const n = hasT[tm] ? 3 : 2;
        if (!c || !c.applicable) { for (let i = 0; i < n; i++) tr.append(el("td", { class: cls + " na" }, "–")); continue; }
        const isBest = tm !== ceiling && c.cor && c.cor.mean === best;
        tr.append(el("td", { class: cls + (isBest ? " best" : "") }, metric(c.cor, 3)), el("td", { class: cls }, metric(c.tocr, 3)));
        if (hasT[tm]) tr.append(el("td", { class: cls }, metric(c.completion_s, 1)));
      }
      body.append(tr);
    }
    sec.append(el("div", { class: "scroll" }, el("table", { class: "data", "data-table": "table3" }, el("thead", {}, head1, head2), body)));
    const rows = cells.filter((c) => c.applicable && c.cor && isNum(c.cor.mean))
      .map((c) => ({ scenario: c.scenario, team: c.team, mean: c.cor.mean, lo: c.cor.lo ?? c.cor.mean, hi: c.cor.hi ?? c.cor.mean, episodes: c.episodes }));
    if (!rows.length) return notRun(sec, "table-cor", "no applicable COR values to chart");
    const perScenario = teams.length * 13 + 14;
    chart(sec, "table-cor", () => ({
      title: "COR per scenario and team (point: mean, bar: 95 % interval)",
      data: { values: rows }, width: 620, height: scenarios.length * perScenario,
      encoding: {
        y: { field: "scenario", type: "nominal", sort: scenarios, title: null, axis: { labelFontSize: 12 } },
        yOffset: { field: "team", type: "nominal", sort: teams },
        color: { field: "team", type: "nominal", sort: teams, scale: teamScale, title: "team" },
        tooltip: [{ field: "scenario" }, { field: "team" }, { field: "mean", title: "COR", format: ".3f" },
          { field: "lo", format: ".3f" }, { field: "hi", format: ".3f" }, { field: "episodes" }],
      },
      layer: [
        { name: "cor_interval", mark: { type: "rule", strokeWidth: 2.5 },
          encoding: { x: { field: "lo", type: "quantitative", scale: { domain: [0, 1] }, axis: { values: [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1], format: ".1f" }, title: "COR (share of transportable objects delivered)" }, x2: { field: "hi" } } },
        { name: "cor_mean", mark: { type: "point", filled: true, size: 55, opacity: 1 },
          encoding: { x: { field: "mean", type: "quantitative" } } },
      ],
    }));
  }

  function renderLearning(doc) {
    const sec = section("learning_curves", "Learning curves", "COR of the evaluation after each training iteration, per run.");
    const pts = [];
    for (const r of arr(doc.learning_curves)) for (const p of arr(r.points)) pts.push(Object.assign({ run: r.run, method: r.method }, p));
    if (!pts.length) return notRun(sec, "learning_curves", "no training logs in this report");
    const row = el("div", { class: "row" });
    sec.append(row);
    const spec = (xf, xt, title) => () => ({
      title, data: { values: pts.filter((p) => isNum(p[xf]) && isNum(p.cor)) }, width: 470, height: 260,
      mark: { type: "line", point: { size: 18 }, strokeWidth: 2 },
      encoding: { x: { field: xf, type: "quantitative", title: xt },
        y: { field: "cor", type: "quantitative", title: "COR", scale: { domain: [0, 1] } },
        color: { field: "run", type: "nominal", title: "run", scale: { scheme: "tableau10" } },
        order: { field: "iteration" },
        tooltip: [{ field: "run" }, { field: "iteration" }, { field: "env_steps", title: "env steps", format: "," },
          { field: "wall_s", title: "wall time (s)", format: ".1f" }, { field: "cor", title: "COR", format: ".3f" }] },
    });
    chart(row, "learning-steps", spec("env_steps", "environment steps", "COR vs environment steps"));
    chart(row, "learning-wall", spec("wall_s", "wall-clock time (s)", "COR vs wall-clock time"));
  }

  // One trajectory: windowed path panels, the task-priority bar and the replay.
  function renderTrajectory(sec, tr, k) {
    const h = isNum(tr.arena_half_extent_m) ? tr.arena_half_extent_m : 4;
    const objs = arr(tr.objects);
    const colour = objectScale(objs);
    const nameOf = {}; objs.forEach((o) => { nameOf[o.object] = objName(o); });
    const labelOf = {}; objs.forEach((o) => { labelOf[o.object] = o.label || (o.class || "?")[0].toUpperCase(); });
    const g = { h, objR: tr.object_radius_m || 0.15, robR: tr.robot_radius_m || 0.16, goalR: tr.goal_radius_m || 0.1,
      goals: objs.map((o) => ({ name: nameOf[o.object], goal_x: o.goal_x, goal_y: o.goal_y })) };
    const ts = [...new Set(arr(tr.robot_frames).map((f) => f.t).concat(arr(tr.object_frames).map((f) => f.t)))].sort((a, b) => a - b);
    const next = {}; ts.forEach((t, i) => { next[t] = i + 1 < ts.length ? ts[i + 1] : t + 1; });
    const timeOf = {}; for (const f of arr(tr.robot_frames).concat(arr(tr.object_frames))) timeOf[f.t] = f.time_s;
    const dt = isNum(tr.dt_s) ? tr.dt_s : 0.1;
    const tEnd = (t) => (timeOf[next[t]] ?? next[t] * dt);
    const rf = arr(tr.robot_frames).map((f) => {
      const th = isNum(f.theta) ? f.theta : 0;
      return Object.assign({}, f, { rname: `R${f.robot}`, tname: f.target >= 0 && nameOf[f.target] ? nameOf[f.target] : "no target",
        t_next: next[f.t], time_end: tEnd(f.t), shade: isNum(f.priority) ? f.priority : 1,
        prio: isNum(f.priority) ? f.priority.toFixed(2) : "n/a",
        hx: f.x + 1.7 * g.robR * Math.cos(th), hy: f.y + 1.7 * g.robR * Math.sin(th) });
    });
    const of = arr(tr.object_frames).map((f) => Object.assign({}, f, { name: nameOf[f.object] || `object ${f.object}`,
      label: labelOf[f.object] || "?", t_next: next[f.t] }));
    sec.append(el("h3", {}, `${tr.scenario} · ${tr.team} · episode ${tr.episode}`),
      el("p", { class: "note" }, `${tr.num_robots ?? "?"} robots, ${tr.num_objects ?? objs.length} objects (L/M/H = light/medium/heavy), ` +
        `${tr.steps ?? "?"} steps of ${+dt.toPrecision(6)} s, ${ts.length} frames drawn; arena ±${h} m.`));
    if (!rf.length && !of.length) return notRun(sec, "trajectory-" + k, "no frames in this trajectory");
    // (a) paths in time windows
    const tMax = Math.max(...rf.concat(of).map((f) => f.time_s));
    const nWin = 4, W = 230, ppm = W / (2 * h);
    const panels = [];
    for (let w = 0; w < nWin; w++) {
      const a = tMax * w / nWin, b = tMax * (w + 1) / nWin, inW = (f) => f.time_s >= a - 1e-9 && f.time_s <= b + 1e-9;
      const rw = rf.filter(inW), ow = of.filter(inW);
      const lastT = Math.max(...rw.concat(ow).map((f) => f.t));
      const objNow = ow.filter((f) => f.t === lastT), robNow = rw.filter((f) => f.t === lastT);
      const layers = arenaLayers(g, ppm, colour, null);
      layers.push(
        { name: "object_paths", data: { values: ow }, mark: { type: "line", strokeWidth: 2, strokeDash: [4, 2], opacity: 0.8 },
          encoding: Object.assign(pos(h, "x", "y"), { color: { field: "name", type: "nominal", scale: colour, title: "object / target" }, detail: { field: "object" }, order: { field: "t" } }) },
        { name: "robot_paths", data: { values: rw }, mark: { type: "line", strokeWidth: 1, color: "#5b6573", opacity: 0.6 },
          encoding: Object.assign(pos(h, "x", "y"), { detail: { field: "robot" }, order: { field: "t" } }) },
        { name: "robot_path_targets", data: { values: rw }, mark: { type: "point", shape: "circle", filled: true, size: 9, opacity: 0.9 },
          encoding: Object.assign(pos(h, "x", "y"), { color: { field: "tname", type: "nominal", scale: colour, title: "object / target" } }) });
      layers.push(...arenaLayers(g, ppm, colour, objNow).slice(2));
      layers.push(
        { name: "robots_end", data: { values: robNow }, mark: { type: "point", shape: "circle", filled: true, fill: "#fff", stroke: "#1d232b", strokeWidth: 1.5, opacity: 1 },
          encoding: Object.assign(pos(h, "x", "y"), { size: { value: area(g.robR, ppm, 7) } }) },
        { name: "robots_end_labels", data: { values: robNow }, mark: { type: "text", fontSize: 9, fontWeight: 700, baseline: "middle", fill: "#1d232b" },
          encoding: Object.assign(pos(h, "x", "y"), { text: { field: "rname" } }) });
      panels.push({ title: `${a.toFixed(1)}–${b.toFixed(1)} s`, width: W, height: W, layer: layers });
    }
    chart(sec, `traj-paths-${k}`, () => ({ hconcat: panels, spacing: 14, resolve: { scale: { color: "shared" } } }));
    // (b) task-priority colour bar
    chart(sec, `traj-priority-${k}`, () => ({
      title: rf.some((f) => isNum(f.priority)) ? "Task priority per robot (colour: target object, opacity: priority of that target)"
        : "Target per robot (colour: target object; this team has no priority layer)",
      data: { values: rf }, width: nWin * (W + 14) + 40, height: Math.max(1, tr.num_robots || 3) * 24,
      // each frame's bar reaches a little into the next one: no anti-aliased seams between frames
      transform: [{ calculate: `datum.time_end + ${0.3 * dt}`, as: "time_end_draw" }],
      mark: { type: "rect", clip: true },
      encoding: {
        x: { field: "time_s", type: "quantitative", title: "time (s)", scale: { domain: [0, tMax], nice: false } },
        x2: { field: "time_end_draw" },
        y: { field: "rname", type: "nominal", title: "robot", sort: "ascending" },
        color: { field: "tname", type: "nominal", scale: colour, title: "target" },
        opacity: { field: "shade", type: "quantitative", scale: { domain: [0, 1], range: [0.12, 1] }, title: "priority" },
        tooltip: [{ field: "rname", title: "robot" }, { field: "time_s", title: "time (s)" }, { field: "tname", title: "target" }, { field: "prio", title: "priority" }],
      },
    }));
    // (c) replay with a time slider (param replay_t, in steps)
    const RW = 440, rppm = RW / (2 * h);
    const step = ts.length > 1 ? Math.max(1, Math.min(...ts.slice(1).map((t, i) => t - ts[i]))) : 1;
    const now = "datum.t <= replay_t && replay_t < datum.t_next";
    const layers = arenaLayers(g, rppm, colour, null);
    layers.push(
      { name: "opt_object_tracks", data: { values: of }, mark: { type: "line", strokeWidth: 1, opacity: 0.25 },
        encoding: Object.assign(pos(h, "x", "y"), { color: { field: "name", type: "nominal", scale: colour, title: "object / target" }, detail: { field: "object" }, order: { field: "t" } }) },
      { name: "opt_robot_trails", data: { values: rf }, transform: [{ filter: "datum.t <= replay_t" }],
        mark: { type: "line", strokeWidth: 1.2, color: "#5b6573", opacity: 0.45 },
        encoding: Object.assign(pos(h, "x", "y"), { detail: { field: "robot" }, order: { field: "t" } }) },
      { name: "objects", data: { values: of }, transform: [{ filter: now }],
        mark: { type: "point", shape: "circle", filled: true, stroke: "#2b3340", strokeWidth: 1, opacity: 0.95 },
        encoding: Object.assign(pos(h, "x", "y"), { color: { field: "name", type: "nominal", scale: colour, title: "object / target" },
          size: { value: area(g.objR, rppm) }, tooltip: [{ field: "name" }, { field: "x", title: "x (m)" }, { field: "y", title: "y (m)" }, { field: "delivered" }] }) },
      { name: "object_labels", data: { values: of }, transform: [{ filter: now }],
        mark: { type: "text", fontSize: 11, fontWeight: 700, fill: "#fff", baseline: "middle" },
        encoding: Object.assign(pos(h, "x", "y"), { text: { field: "label" } }) },
      { name: "robots", data: { values: rf }, transform: [{ filter: now }],
        mark: { type: "point", shape: "circle", filled: true, stroke: "#1d232b", strokeWidth: 2, opacity: 1 },
        encoding: Object.assign(pos(h, "x", "y"), { color: { field: "tname", type: "nominal", scale: colour, title: "object / target" },
          size: { value: area(g.robR, rppm) },
          tooltip: [{ field: "rname", title: "robot" }, { field: "tname", title: "target" }, { field: "prio", title: "priority" }, { field: "x", title: "x (m)" }, { field: "y", title: "y (m)" }] }) },
      { name: "robot_headings", data: { values: rf }, transform: [{ filter: now }], mark: { type: "rule", strokeWidth: 2.5, color: "#1d232b" },
        encoding: Object.assign(pos(h, "x", "y"), { x2: { field: "hx" }, y2: { field: "hy" } }) },
      { name: "robot_labels", data: { values: rf }, transform: [{ filter: now }], mark: { type: "text", fontSize: 10, fontWeight: 700, dy: -14, fill: "#1d232b" },
        encoding: Object.assign(pos(h, "x", "y"), { text: { field: "rname" } }) },
      { name: "clock", data: { values: [{ x: -h, y: h }] },
        mark: { type: "text", align: "left", baseline: "top", dx: 6, dy: 6, fontSize: 12, fill: "#1d232b",
          text: { expr: `'t = ' + format(replay_t * ${dt}, '.1f') + ' s (step ' + replay_t + ')'` } },
        encoding: pos(h, "x", "y") });
    chart(sec, `traj-replay-${k}`, () => ({
      title: "Replay (drag the slider): robots filled with their target's colour, black tick = heading, rings = goals",
      width: RW, height: RW, layer: layers,
      params: [{ name: "replay_t", value: ts[0], bind: { input: "range", min: ts[0], max: ts[ts.length - 1], step, name: "step t " } }],
    }));
  }

  function renderTrajectories(doc) {
    const sec = section("trajectories", "Trajectories (Fig. 5)",
      "Per episode: object paths (dashed, object colour) and robot paths (dots coloured by the robot's target) in four time windows, " +
      "goal rings in their object's colour, discs labelled L/M/H by weight class; then each robot's target and priority over time, and a replay.", "Trajectories");
    const trs = arr(doc.trajectories);
    if (!trs.length) return notRun(sec, "trajectories", "no recorded trajectories in this report");
    trs.forEach((tr, k) => guarded(sec, `trajectory-${k}`, () => renderTrajectory(sec, tr, k)));
  }

  function renderOptimality(doc) {
    const sec = section("optimality", "Optimality gap",
      "Per episode, the time robots spent on heavy (immovable) objects, in undermanned coalitions and idle, and the completion time beyond the oracle's makespan.", "Optimality");
    const opt = arr(doc.optimality);
    if (!opt.length) return notRun(sec, "optimality", "no optimality audit in this report");
    const labels = opt.map((o) => label(o.scenario, o.team));
    const Q = [["heavy_robot_s", "robot-time on heavy objects (robot·s)"], ["undermanned_robot_s", "robot-time undermanned (robot·s)"],
      ["idle_robot_s", "idle robot-time (robot·s)"], ["makespan_gap_s", "completion − oracle makespan (s)"]];
    const long = [];
    for (const o of opt) for (const e of arr(o.episodes)) {
      const v = Object.assign({}, e);
      v.makespan_gap_s = isNum(e.completion_s) && isNum(e.oracle_makespan_s) ? e.completion_s - e.oracle_makespan_s : null;
      for (const [q, qt] of Q) if (isNum(v[q])) long.push({ label: label(o.scenario, o.team), team: o.team, quantity: qt, value: v[q], episode: e.episode });
    }
    if (long.length) {
      const present = Q.filter(([, qt]) => long.some((r) => r.quantity === qt));
      chart(sec, "opt-gaps", () => ({
        title: "Per-episode gap quantities (box: quartiles, whiskers: min–max)",
        columns: 2, concat: present.map(([, qt]) => ({
          width: 380, height: labels.length * 26, data: { values: long.filter((r) => r.quantity === qt) },
          mark: { type: "boxplot", extent: "min-max", size: 16 },
          encoding: { x: { field: "value", type: "quantitative", title: qt },
            y: { field: "label", type: "nominal", sort: labels, title: null },
            color: { field: "team", type: "nominal", title: "team", scale: teamScale } } })),
      }));
    } else notRun(sec, "opt-gaps", "no per-episode optimality records");
    const row = el("div", { class: "row" }); sec.append(row);
    const shares = [];
    for (const o of opt) {
      if (isNum(o.optimal_share)) shares.push({ label: label(o.scenario, o.team), measure: "optimal share", value: o.optimal_share, decisions: o.decisions });
      if (isNum(o.agree_share)) shares.push({ label: label(o.scenario, o.team), measure: "agrees with optimum", value: o.agree_share, decisions: o.decisions });
    }
    if (shares.length) chart(row, "opt-shares", () => ({
      title: "Allocation decisions: optimal and agreeing shares", data: { values: shares },
      width: 320, height: labels.length * 40, mark: { type: "bar", height: { band: 0.9 } },
      encoding: { y: { field: "label", type: "nominal", sort: labels, title: null }, yOffset: { field: "measure", type: "nominal" },
        x: { field: "value", type: "quantitative", title: "share of decisions", scale: { domain: [0, 1] } },
        color: { field: "measure", type: "nominal", title: null, scale: { range: ["#4e79a7", "#a0cbe8"] } },
        tooltip: [{ field: "label" }, { field: "measure" }, { field: "value", format: ".3f" }, { field: "decisions" }] } }));
    else notRun(row, "opt-shares", "no decision shares");
    const ce = [];
    for (const o of opt) for (const c of arr(o.coalition_errors)) if (isNum(c.count)) ce.push({ label: label(o.scenario, o.team), kind: c.kind, count: c.count });
    if (ce.length) chart(row, "opt-coalition", () => ({
      title: "Coalition errors (decisions)", data: { values: ce }, width: 320, height: labels.length * 40,
      mark: { type: "bar" },
      encoding: { y: { field: "label", type: "nominal", sort: labels, title: null }, x: { field: "count", type: "quantitative", title: "decisions", stack: "zero" },
        color: { field: "kind", type: "nominal", title: "error kind", scale: { scheme: "set2" } },
        tooltip: [{ field: "label" }, { field: "kind" }, { field: "count" }] } }));
    else notRun(row, "opt-coalition", "no coalition errors recorded");
  }

  const SEVERITIES = ["info", "warning", "critical"];
  function renderCollisions(doc) {
    const c = doc.collisions;
    const sec = section("collisions", "Collisions (FCL audit)", null, "Collisions");
    if (!c || (!arr(c.events).length && !arr(c.clearance).length && !isNum(c.episodes)))
      return notRun(sec, "collisions", "no collision audit in this report");
    const ev = arr(c.events).map((e) => Object.assign({ label: label(e.scenario, e.team) }, e));
    const bySev = SEVERITIES.map((s) => `${s} ${ev.filter((e) => e.severity === s).length}`).join(", ");
    sec.append(el("p", { class: "caption" }, `${ev.length} events over ${c.episodes ?? "?"} episodes (${bySev}).`));
    if (ev.length) {
      const groups = [...new Set(ev.map((e) => e.label))], kinds = [...new Set(ev.map((e) => e.kind))].sort();
      chart(sec, "coll-timeline", () => ({
        title: "Events: time in episode vs episode (colour: kind, shape and size: severity)",
        vconcat: groups.map((gname) => ({
          title: { text: gname, fontSize: 12, fontWeight: 500 }, width: 900, height: 160,
          data: { values: ev.filter((e) => e.label === gname) },
          mark: { type: "point", filled: true, opacity: 0.85 },
          encoding: { x: { field: "time_s", type: "quantitative", title: "time in episode (s)" },
            y: { field: "episode", type: "quantitative", title: "episode" },
            color: { field: "kind", type: "nominal", scale: { domain: kinds, scheme: "dark2" }, title: "kind" },
            shape: { field: "severity", type: "nominal", scale: { domain: SEVERITIES, range: ["circle", "triangle-up", "diamond"] }, title: "severity" },
            size: { field: "severity", type: "ordinal", scale: { domain: SEVERITIES, range: [35, 90, 180] }, title: "severity" },
            tooltip: [{ field: "kind" }, { field: "severity" }, { field: "a", title: "between" }, { field: "b", title: "and" }, { field: "episode" }, { field: "time_s", title: "time (s)" },
              { field: "depth_m", title: "depth (m)" }, { field: "clearance_m", title: "clearance (m)" }, { field: "relative_speed_mps", title: "relative speed (m/s)" }] } })),
        resolve: { scale: { x: "shared", y: "shared", color: "shared", shape: "shared", size: "shared" } },
      }));
      const top = ev.filter((e) => e.severity !== "info").sort((a, b) => SEVERITIES.indexOf(b.severity) - SEVERITIES.indexOf(a.severity) || (b.depth_m || 0) - (a.depth_m || 0)).slice(0, 10);
      if (top.length) {
        sec.append(el("h3", {}, `Worst events (${top.length} of ${ev.filter((e) => e.severity !== "info").length} warning or critical)`));
        table(sec, [{ title: "severity", cls: "left", get: (e) => badge(e.severity, e.severity === "critical" ? "fail" : "warn") },
          { title: "kind", cls: "left", get: (e) => e.kind }, { title: "between", cls: "left", get: (e) => `${e.a} – ${e.b}` },
          { title: "scenario · team", cls: "left", get: (e) => e.label }, { title: "episode", get: (e) => e.episode },
          { title: "time (s)", get: (e) => fmt(e.time_s, 2) }, { title: "depth (m)", get: (e) => fmt(e.depth_m, 4) },
          { title: "rel. speed (m/s)", get: (e) => fmt(e.relative_speed_mps, 2) }], top);
      }
    } else sec.append(el("p", { class: "note", "data-empty": "coll-timeline" }, "No collision events."));
    const cl = arr(c.clearance).filter((r) => isNum(r.time_s) && isNum(r.min_clearance_m)).map((r) => Object.assign({ label: label(r.scenario, r.team) }, r));
    if (cl.length) {
      const groups = [...new Set(cl.map((r) => r.label))];
      chart(sec, "coll-clearance", () => ({
        title: "Minimum clearance over the episodes, per pair class (below 0: contact)",
        columns: 2, concat: groups.map((gname) => ({
          title: { text: gname, fontSize: 12, fontWeight: 500 }, width: 440, height: 220,
          layer: [
            { name: "clearance", data: { values: cl.filter((r) => r.label === gname) }, mark: { type: "line", strokeWidth: 2 },
              encoding: { x: { field: "time_s", type: "quantitative", title: "time (s)" },
                y: { field: "min_clearance_m", type: "quantitative", title: "minimum clearance (m)" },
                color: { field: "pair_class", type: "nominal", title: "pair class", scale: { scheme: "dark2" } } } },
            { name: "opt_zero", data: { values: [{ z: 0 }] }, mark: { type: "rule", color: "#b3261e", strokeDash: [4, 3] },
              encoding: { y: { field: "z", type: "quantitative" } } }] })),
      }));
    } else notRun(sec, "coll-clearance", "no clearance curves");
  }

  function renderSpecs(doc) {
    const s = doc.specifications;
    const sec = section("specifications", "Safety specifications (STL robustness)",
      "Robustness > 0: the episode satisfies the specification with that margin; < 0: violated.", "Specifications");
    if (!s || (!arr(s.summary).length && !arr(s.robustness).length)) return notRun(sec, "specifications", "no specification audit in this report");
    const formula = Object.fromEntries(arr(s.specs).map((x) => [x.name, x.formula]));
    if (arr(s.summary).length) table(sec, [
      { title: "specification", cls: "left", get: (r) => r.spec }, { title: "formula", cls: "wrap", get: (r) => el("code", {}, formula[r.spec] || "") },
      { title: "scenario · team", cls: "left", get: (r) => label(r.scenario, r.team) }, { title: "episodes", get: (r) => r.episodes ?? "–" },
      { title: "violations", get: (r) => r.violations ?? "–" }, { title: "min robustness", get: (r) => fmt(r.min_robustness, 3) },
      { title: "mean robustness", get: (r) => fmt(r.mean_robustness, 3) },
      { title: "", cls: "left", get: (r) => (r.violations > 0 ? badge("violated", "fail") : badge("holds", "pass")) }],
      s.summary, (r) => (r.violations > 0 ? "bad" : null));
    const rob = arr(s.robustness).filter((r) => isNum(r.robustness))
      .map((r) => Object.assign({ label: label(r.scenario, r.team), status: r.robustness < 0 ? "violated" : "satisfied" }, r));
    if (!rob.length) return notRun(sec, "spec-robustness", "no per-episode robustness values");
    const names = [...new Set(rob.map((r) => r.spec))];
    chart(sec, "spec-robustness", () => ({
      title: "Per-episode robustness (one tick per episode; red line: 0)",
      vconcat: names.map((n) => {
        const d = rob.filter((r) => r.spec === n), ls = [...new Set(d.map((r) => r.label))];
        return { title: { text: n + (formula[n] ? ":  " + formula[n] : ""), fontSize: 12, fontWeight: 500 }, width: 760, height: ls.length * 30,
          layer: [
            { name: "robustness", data: { values: d }, mark: { type: "tick", thickness: 2, opacity: 0.7 },
              encoding: { x: { field: "robustness", type: "quantitative", title: "robustness" }, y: { field: "label", type: "nominal", title: null },
                color: { field: "status", type: "nominal", scale: { domain: ["satisfied", "violated"], range: ["#4e79a7", "#d62728"] }, title: "episode" },
                tooltip: [{ field: "label" }, { field: "episode" }, { field: "robustness", format: ".4f" }] } },
            { name: "opt_zero", data: { values: [{ z: 0 }] }, mark: { type: "rule", color: "#b3261e", strokeWidth: 1.5 },
              encoding: { x: { field: "z", type: "quantitative" } } }] };
      }),
      resolve: { scale: { color: "shared" } },
    }));
  }

  function renderFalsification(doc) {
    const sec = section("falsification", "Falsification",
      "Best (lowest) robustness found so far vs rollouts, for the optimizer and uniform random search with the same budget; " +
      "a diamond marks each method's first violation (robustness < 0).");
    const fs = arr(doc.falsification);
    if (!fs.length) return notRun(sec, "falsification", "no falsification in this report");
    const panels = [];
    fs.forEach((f, k) => {
      const pts = [], firsts = [];
      for (const s of arr(f.searches)) {
        for (const p of arr(s.curve)) if (isNum(p.rollout)) pts.push({ method: s.method, rollout: p.rollout, robustness: p.robustness, best: p.best });
        if (isNum(s.first_violation)) {
          const at = arr(s.curve).find((p) => p.rollout === s.first_violation);
          firsts.push({ method: s.method, rollout: s.first_violation, best: at && isNum(at.best) ? at.best : (isNum(s.min_robustness) ? s.min_robustness : 0), text: `first violation: ${s.first_violation}` });
        }
      }
      const title = `${f.scenario} · ${f.team} · ${f.spec} (budget ${f.budget ?? "?"})`;
      const summary = arr(f.searches).map((s) => `${s.method}: min ${fmt(s.min_robustness, 3)}, first violation ${s.first_violation ?? "none"}`).join("; ");
      if (!pts.length) { sec.append(el("p", { class: "note" }, `${title}: ${summary} (no curves recorded).`)); return; }
      const xs = { field: "rollout", type: "quantitative", title: "rollout", scale: { domain: [0, f.budget || Math.max(...pts.map((p) => p.rollout))] } };
      const methodColour = { field: "method", type: "nominal", title: "search", scale: { domain: ["optimizer", "random"], range: ["#d62728", "#4e79a7"] } };
      panels.push({ title: { text: title, subtitle: summary, fontSize: 12, fontWeight: 500 }, width: 440, height: 240,
        layer: [
          { name: "opt_raw", data: { values: pts.filter((p) => isNum(p.robustness)) }, mark: { type: "point", size: 10, opacity: 0.3, filled: true },
            encoding: { x: xs, y: { field: "robustness", type: "quantitative" }, color: methodColour } },
          { name: "best", data: { values: pts.filter((p) => isNum(p.best)) }, mark: { type: "line", strokeWidth: 2.2, interpolate: "step-after" },
            encoding: { x: xs, y: { field: "best", type: "quantitative", title: "robustness (best so far)" }, color: methodColour,
              tooltip: [{ field: "method" }, { field: "rollout" }, { field: "best", format: ".4f" }] } },
          { name: "opt_zero", data: { values: [{ z: 0 }] }, mark: { type: "rule", color: "#1d232b", strokeDash: [4, 3] }, encoding: { y: { field: "z", type: "quantitative" } } },
          { name: "opt_first", data: { values: firsts }, mark: { type: "point", shape: "diamond", size: 150, filled: true, stroke: "#1d232b", strokeWidth: 1, opacity: 1 },
            encoding: { x: xs, y: { field: "best", type: "quantitative" }, color: methodColour, tooltip: [{ field: "method" }, { field: "text" }] } },
        ].filter((l) => l.data.values.length > 0) });
    });
    if (panels.length) chart(sec, "fals-curves", () => ({ columns: 2, concat: panels, resolve: { scale: { color: "shared" } } }));
    const trs = arr(doc.trajectories), t0 = trs[0] || {};
    fs.forEach((f, k) => {
      const wc = f.worst_case;
      if (!wc || (!arr(wc.robots).length && !arr(wc.objects).length)) return;
      sec.append(el("h3", {}, `Worst case: ${f.scenario} · ${f.team} · ${f.spec}`),
        el("p", { class: "note" }, "Initial configuration with the lowest robustness found" + (f.worst_case_file ? "; saved as " : "."), f.worst_case_file ? el("code", {}, f.worst_case_file) : null));
      guarded(sec, `fals-worst-${k}`, () => {
        const coords = arr(wc.robots).concat(arr(wc.objects)).flatMap((p) => [Math.abs(p.x), Math.abs(p.y), Math.abs(p.goal_x || 0), Math.abs(p.goal_y || 0)]);
        const h = isNum(t0.arena_half_extent_m) ? t0.arena_half_extent_m : Math.ceil(Math.max(1, ...coords.filter(isNum)) + 0.5);
        const objs = arr(wc.objects).map((o, i) => ({ object: i, label: (o.class || "?")[0].toUpperCase(), x: o.x, y: o.y, goal_x: o.goal_x, goal_y: o.goal_y }));
        const colour = objectScale(objs);
        objs.forEach((o) => { o.name = objName(o); });
        const g = { h, objR: t0.object_radius_m || 0.15, robR: t0.robot_radius_m || 0.16, goalR: t0.goal_radius_m || 0.1,
          goals: objs.map((o) => ({ name: o.name, goal_x: o.goal_x, goal_y: o.goal_y })) };
        const W = 380, ppm = W / (2 * h);
        const robots = arr(wc.robots).map((r, i) => ({ rname: `R${i}`, x: r.x, y: r.y,
          hx: r.x + 1.7 * g.robR * Math.cos(r.theta || 0), hy: r.y + 1.7 * g.robR * Math.sin(r.theta || 0) }));
        const layers = arenaLayers(g, ppm, colour, objs);
        layers.push(
          { name: "opt_links", data: { values: objs }, mark: { type: "rule", strokeDash: [3, 3], opacity: 0.6 },
            encoding: Object.assign(pos(h, "x", "y"), { x2: { field: "goal_x" }, y2: { field: "goal_y" }, color: { field: "name", type: "nominal", scale: colour, title: "object / target" } }) },
          { name: "robots", data: { values: robots }, mark: { type: "point", shape: "circle", filled: true, fill: "#fff", stroke: "#1d232b", strokeWidth: 2, opacity: 1 },
            encoding: Object.assign(pos(h, "x", "y"), { size: { value: area(g.robR, ppm) }, tooltip: [{ field: "rname" }, { field: "x" }, { field: "y" }] }) },
          { name: "robot_headings", data: { values: robots }, mark: { type: "rule", strokeWidth: 2.5, color: "#1d232b" },
            encoding: Object.assign(pos(h, "x", "y"), { x2: { field: "hx" }, y2: { field: "hy" } }) },
          { name: "robot_labels", data: { values: robots }, mark: { type: "text", fontSize: 10, fontWeight: 700, dy: -13 },
            encoding: Object.assign(pos(h, "x", "y"), { text: { field: "rname" } }) });
        chart(sec, `fals-worst-${k}`, () => ({ width: W, height: W, layer: layers }));
      });
    });
  }

  function renderInvariants(doc) {
    const inv = doc.invariants;
    const sec = section("invariants", "Invariants (runtime monitors and SMT proofs)", null, "Invariants");
    if (!inv || (!arr(inv.monitors).length && !arr(inv.proofs).length)) return notRun(sec, "invariants", "no monitors or proofs in this report");
    if (arr(inv.monitors).length) {
      sec.append(el("h3", {}, "Runtime monitors"));
      table(sec, [{ title: "id", cls: "left", get: (m) => m.id }, { title: "description", cls: "wrap", get: (m) => m.description },
        { title: "checks", get: (m) => (isNum(m.checks) ? m.checks.toLocaleString("en-US") : "–") },
        { title: "violations", get: (m) => m.violations ?? "–" },
        { title: "status", cls: "left", get: (m) => (m.violations > 0 ? badge("violated", "fail") : badge("ok", "pass")) }],
      inv.monitors, (m) => (m.violations > 0 ? "bad" : null)).setAttribute("data-table", "monitors");
    } else notRun(sec, "monitors", "no runtime monitors");
    if (arr(inv.proofs).length) {
      sec.append(el("h3", {}, "Proofs"));
      // A row is judged by "expected" when present (the paper's variant is expected to be
      // refuted: Z3 finds its counterexample), else refuted/error is bad.
      const bad = (p) => (typeof p.expected === "boolean" ? !p.expected
                                                          : p.status === "refuted" || p.status === "error");
      const cls = (p) => (bad(p) ? "fail" : p.status === "unknown" ? "warn" : "pass");
      table(sec, [{ title: "id", cls: "left", get: (p) => p.id }, { title: "description", cls: "wrap", get: (p) => p.description },
        { title: "status", cls: "left", get: (p) => badge((p.status || "?") + (typeof p.expected === "boolean" ? (p.expected ? " (expected)" : " (NOT expected)") : ""), cls(p)) },
        { title: "time (s)", get: (p) => fmt(p.seconds, 2) }],
      inv.proofs, (p) => (bad(p) ? "bad" : null)).setAttribute("data-table", "proofs");
    } else notRun(sec, "proofs", "no proofs");
  }

  // ---------------------------------------------------------------- main
  function finish() {
    if (errors.length) {
      const box = el("div", { class: "chart-error", id: "render-errors" }, `${errors.length} chart(s) failed to render:\n` + errors.join("\n"));
      root.prepend(box);
    }
    window.__tihdpReport = { charts, errors };
    document.body.dataset.rendered = "true";
  }
  let doc = null, teamScale = null;
  try {
    doc = JSON.parse(document.getElementById("report-data").textContent);
    if (!doc || doc.format !== "tihdp-report") throw new Error(`not a tihdp-report document (format ${doc && doc.format})`);
  } catch (e) {
    fail(root, "report-data", e);
    finish();
    return;
  }
  if (typeof vegaEmbed !== "function") fail(root, "vendor", new Error("vegaEmbed is not loaded"));
  // One colour per team on every chart: Table III's column order first, then any other team.
  const teamNames = [...new Set(arr(doc.table && doc.table.teams).concat(arr(doc.table && doc.table.cells).map((c) => c.team),
    arr(doc.optimality).map((o) => o.team)).filter((t) => typeof t === "string"))];
  teamScale = { domain: teamNames, range: PALETTE.slice(0, Math.max(1, teamNames.length)) };
  renderMeta(doc);
  const steps = [["verdict", renderVerdict], ["table", renderTable], ["learning_curves", renderLearning],
    ["trajectories", renderTrajectories], ["optimality", renderOptimality], ["collisions", renderCollisions],
    ["specifications", renderSpecs], ["falsification", renderFalsification], ["invariants", renderInvariants]];
  for (const [key, fn] of steps) guarded(root, key, () => fn(doc));
  Promise.all(pending).then(finish, (e) => { fail(root, "render", e); finish(); });
})();
