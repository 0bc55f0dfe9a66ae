// Headless check of an assembled TIHDP report page (reports/html/SCHEMA.md) in Debian's Chromium.
// Usage: node tests/browser/report_browser_test.mjs REPORT.html SCREENSHOT.png [--expect-minimal]
// Exits 1 with a message on the first failed assertion; prints one PASS line otherwise.
import { createRequire } from "node:module";
import { existsSync } from "node:fs";
import { resolve, dirname, join } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const require = createRequire(join(dirname(fileURLToPath(import.meta.url)), "../../reports/html/package.json"));
const puppeteer = require("puppeteer-core");

const args = process.argv.slice(2);
const minimal = args.includes("--expect-minimal");
const [htmlPath, shotPath] = args.filter((a) => !a.startsWith("--"));
if (!htmlPath || !shotPath) {
  console.error("usage: report_browser_test.mjs REPORT.html SCREENSHOT.png [--expect-minimal]");
  process.exit(2);
}
const SECTIONS = ["table", "learning_curves", "trajectories", "optimality", "collisions", "specifications", "falsification", "invariants"];
const TIMEOUT_MS = Number(process.env.REPORT_TEST_TIMEOUT_MS) || 30000;

let browser;
async function failWith(msg) {
  console.error(`FAIL ${htmlPath}: ${msg}`);
  if (browser) await browser.close().catch(() => {});
  process.exit(1);
}
const check = async (cond, msg) => { if (!cond) await failWith(msg); };

const exe = process.env.CHROMIUM || "/usr/bin/chromium";
await check(existsSync(exe), `no Chromium at ${exe} (set CHROMIUM or run scripts/setup_web.sh)`);
await check(existsSync(htmlPath), `no such file ${htmlPath}`);
const launchArgs = ["--headless=new", "--disable-gpu", "--allow-file-access-from-files", "--font-render-hinting=none"];
if (process.getuid && process.getuid() === 0) launchArgs.push("--no-sandbox");
browser = await puppeteer.launch({ executablePath: exe, headless: true, args: launchArgs });
const page = await browser.newPage();
await page.setViewport({ width: 1440, height: 1000 });

const problems = [];          // console errors/warnings, page errors, any non-file request
page.on("console", (m) => { if (m.type() === "error" || m.type() === "warn" || m.type() === "warning") problems.push(`console.${m.type()}: ${m.text()}`); });
page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
page.on("requestfailed", (r) => problems.push(`request failed: ${r.url()}`));
page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) problems.push(`external request: ${r.url()}`); });

await page.goto(pathToFileURL(resolve(htmlPath)).href, { waitUntil: "load" });
// Wait for the page to say it is done, stopping early on the first page or console error.
const t0 = Date.now();
for (;;) {
  if (problems.length) await failWith(problems.join("\n  "));
  if (await page.evaluate(() => document.body.dataset.rendered === "true")) break;
  if (Date.now() - t0 > TIMEOUT_MS) await failWith(`page did not finish rendering within ${TIMEOUT_MS / 1000} s (document.body.dataset.rendered never "true")`);
  await new Promise((r) => setTimeout(r, 100));
}
await check(problems.length === 0, problems.join("\n  "));

const state = await page.evaluate(() => {
  const R = window.__tihdpReport;
  if (!R) return { missing: true };
  // Leaf data marks (role "mark", not groups), summed over facet/concat cells by mark name.
  function marks(view) {
    const acc = {};
    (function walk(node) {
      if (!node) return;
      if (node.marktype) {
        if (node.marktype !== "group" && node.role === "mark") {
          const a = (acc[node.name] = acc[node.name] || { items: 0, finite: 0 });
          for (const it of node.items || []) { a.items++; if (Number.isFinite(it.x) && Number.isFinite(it.y)) a.finite++; }
        }
        for (const it of node.items || []) for (const c of it.items || []) walk(c);
      }
    })(view.scenegraph().root);
    return acc;
  }
  const data = JSON.parse(document.getElementById("report-data").textContent);
  return {
    errors: R.errors,
    views: Object.keys(R.charts),
    containers: [...document.querySelectorAll("[data-chart]")].map((e) => e.dataset.chart),
    marks: Object.fromEntries(Object.entries(R.charts).map(([n, v]) => [n, marks(v)])),
    notRun: [...document.querySelectorAll("[data-not-run]")].map((e) => e.dataset.notRun),
    chartErrors: document.querySelectorAll(".chart-error").length,
    verdict: document.querySelector("[data-verdict]") && document.querySelector("[data-verdict]").dataset.verdict,
    gates: [...document.querySelectorAll("[data-gate]")].map((e) => e.dataset.gate),
    data,
  };
});
await check(!state.missing, "window.__tihdpReport is not set");
await check(state.errors.length === 0, `render errors: ${state.errors.join("; ")}`);
await check(state.chartErrors === 0, `${state.chartErrors} chart error box(es) on the page`);
await check(state.verdict === state.data.verdict.overall, `verdict banner shows "${state.verdict}", data says "${state.data.verdict.overall}"`);
await check(JSON.stringify(state.gates) === JSON.stringify(state.data.verdict.gates.map((g) => g.name)),
  `gates on the page ${JSON.stringify(state.gates)} differ from the data`);

if (minimal) {
  for (const s of SECTIONS) await check(state.notRun.includes(s), `section "${s}" has no "not run" note`);
  await check(state.containers.length === 0, `minimal report drew charts: ${state.containers.join(", ")}`);
  await page.screenshot({ path: shotPath, fullPage: true });
  console.log(`PASS ${htmlPath}: minimal report, ${SECTIONS.length} "not run" notes, no charts, no errors; screenshot ${shotPath}`);
  await browser.close();
  process.exit(0);
}

// Charts the data calls for (each present, non-empty section must draw them).
const d = state.data, expected = [];
const nonEmpty = (a) => Array.isArray(a) && a.length > 0;
if (d.table && nonEmpty(d.table.cells)) expected.push("table-cor");
if (nonEmpty(d.learning_curves) && d.learning_curves.some((r) => nonEmpty(r.points))) expected.push("learning-steps", "learning-wall");
(d.trajectories || []).forEach((t, k) => { if (nonEmpty(t.robot_frames)) expected.push(`traj-paths-${k}`, `traj-priority-${k}`, `traj-replay-${k}`); });
if (nonEmpty(d.optimality)) {
  if (d.optimality.some((o) => nonEmpty(o.episodes))) expected.push("opt-gaps");
  expected.push("opt-shares");
  if (d.optimality.some((o) => nonEmpty(o.coalition_errors))) expected.push("opt-coalition");
}
if (d.collisions && nonEmpty(d.collisions.events)) expected.push("coll-timeline");
if (d.collisions && nonEmpty(d.collisions.clearance)) expected.push("coll-clearance");
if (d.specifications && nonEmpty(d.specifications.robustness)) expected.push("spec-robustness");
if (nonEmpty(d.falsification)) {
  if (d.falsification.some((f) => (f.searches || []).some((s) => nonEmpty(s.curve)))) expected.push("fals-curves");
  d.falsification.forEach((f, k) => { if (f.worst_case && nonEmpty(f.worst_case.robots)) expected.push(`fals-worst-${k}`); });
}
// A section counts as run when it has data to show (as the page decides; SCHEMA.md: "missing or empty").
const ran = {
  table: (x) => nonEmpty(x.cells), collisions: (x) => nonEmpty(x.events) || nonEmpty(x.clearance) || Number.isFinite(x.episodes),
  specifications: (x) => nonEmpty(x.summary) || nonEmpty(x.robustness), invariants: (x) => nonEmpty(x.monitors) || nonEmpty(x.proofs),
  learning_curves: (x) => nonEmpty(x) && x.some((r) => nonEmpty(r.points)),
};
for (const s of SECTIONS) {
  const present = !!d[s] && (ran[s] ? ran[s](d[s]) : nonEmpty(d[s]));
  if (present) await check(!state.notRun.includes(s), `section "${s}" has data but says "not run"`);
  else await check(state.notRun.includes(s), `section "${s}" is missing but has no "not run" note`);
}
for (const n of expected) await check(state.containers.includes(n), `no chart container data-chart="${n}"`);
for (const n of state.containers) await check(state.views.includes(n), `chart container "${n}" has no vega view`);
let items = 0;
for (const n of state.views) {
  const m = state.marks[n];
  await check(Object.keys(m).length > 0, `chart "${n}" has no data marks`);
  for (const [mark, c] of Object.entries(m)) {
    if (mark.startsWith("opt_")) { items += c.items; continue; }   // layers allowed to be empty
    await check(c.items > 0, `chart "${n}": mark "${mark}" has no items (its data is empty or filtered out)`);
    await check(c.finite > 0, `chart "${n}": mark "${mark}" has no item with a finite position`);
    items += c.items;
  }
}

// Axis labels are distinct ("0.0 0.1 0.1 0.1 0.2" read as a broken axis), and the trajectory
// captions print the control step as a person writes it (a float's 0.10000000149011612 as 0.1).
for (const n of state.views) {
  const labels = await page.evaluate((name) => {
    const axes = [];
    (function walk(node, axis) {
      if (!node) return;
      if (node.role === "axis") axis = [];
      if (node.role === "axis-label" && axis) for (const it of node.items || []) axis.push(String(it.text));
      for (const it of node.items || []) for (const c of it.items || []) walk(c, axis);
      if (node.role === "axis" && axis) axes.push(axis);
    })(window.__tihdpReport.charts[name].scenegraph().root, null);
    return axes;
  }, n);
  for (const axis of labels) {
    await check(new Set(axis).size === axis.length, `chart "${n}": an axis repeats tick labels: ${axis.join(" ")}`);
  }
}
const captions = await page.evaluate(() => [...document.querySelectorAll("p.note")].map((p) => p.textContent).filter((t) => / steps of /.test(t)));
await check(captions.length === (d.trajectories || []).filter((t) => nonEmpty(t.robot_frames)).length,
  `${captions.length} trajectory caption(s) with "steps of"`);
for (const c of captions) await check(!/steps of [0-9.]{9,} s/.test(c), `trajectory caption prints a float as a double: ${c}`);
await check(captions.some((c) => / steps of 0\.1 s/.test(c)), `no caption reads "steps of 0.1 s": ${captions.join(" | ")}`);

// Fig. 5 panels: each time window draws its own frames (not one window's data in every panel).
for (const n of state.views.filter((v) => v.startsWith("traj-paths-"))) {
  const ends = await page.evaluate((name) => {
    const out = [];
    (function walk(node) {
      if (!node) return;
      if (node.role === "mark" && /^objects/.test(node.name || "")) out.push(Math.max(...node.items.map((it) => it.datum.t)));
      for (const it of node.items || []) for (const c of it.items || []) walk(c);
    })(window.__tihdpReport.charts[name].scenegraph().root);
    return out;
  }, n);
  await check(ends.length >= 2 && new Set(ends).size === ends.length,
    `${n}: the time-window panels do not show different frames (last frame per panel: ${JSON.stringify(ends)})`);
}

// Replay: moving the slider moves the robots.
const replays = state.views.filter((n) => n.startsWith("traj-replay-"));
await check(replays.length === (d.trajectories || []).filter((t) => nonEmpty(t.robot_frames)).length, "not one replay per trajectory");
for (const n of replays) {
  const read = () => page.evaluate((name) => {
    const v = window.__tihdpReport.charts[name], out = [];
    (function walk(node) {
      if (!node) return;
      if (node.marktype === "symbol" && node.role === "mark" && /^robots/.test(node.name || ""))
        for (const it of node.items) out.push([it.datum.robot, Math.round(it.x * 10) / 10, Math.round(it.y * 10) / 10]);
      for (const it of node.items || []) for (const c of it.items || []) walk(c);
    })(v.scenegraph().root);
    return { t: v.signal("replay_t"), robots: out.sort((a, b) => a[0] - b[0]) };
  }, n);
  const before = await read();
  const nRobots = d.trajectories[Number(n.split("-").pop())].num_robots;
  await check(before.robots.length === nRobots, `${n}: ${before.robots.length} robot marks at the start, expected ${nRobots}`);
  const slider = await page.$(`[data-chart="${n}"] input[type=range]`);
  await check(slider, `${n}: no range input (slider) in the chart`);
  const target = await slider.evaluate((inp) => {
    const min = Number(inp.min), max = Number(inp.max), step = Number(inp.step) || 1;
    const v = min + Math.round((max - min) * 0.6 / step) * step;
    inp.value = String(v);
    inp.dispatchEvent(new Event("input", { bubbles: true }));
    return v;
  });
  let after;
  for (let i = 0; i < 40; i++) {
    await new Promise((r) => setTimeout(r, 50));
    after = await read();
    if (JSON.stringify(after.robots) !== JSON.stringify(before.robots)) break;
  }
  await check(after.t === target, `${n}: slider set to ${target} but replay_t is ${after.t}`);
  await check(after.robots.length === nRobots, `${n}: ${after.robots.length} robot marks after moving the slider, expected ${nRobots}`);
  await check(JSON.stringify(after.robots) !== JSON.stringify(before.robots),
    `${n}: robots did not move when the slider went from t=${before.t} to ${target}: ${JSON.stringify(after.robots)}`);
}
await check(problems.length === 0, problems.join("\n  "));
await page.screenshot({ path: shotPath, fullPage: true });
console.log(`PASS ${htmlPath}: ${state.views.length} charts (${items} marks), ${replays.length} replay slider(s) move the robots, no errors; screenshot ${shotPath}`);
await browser.close();
