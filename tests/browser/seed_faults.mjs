// Proves the browser test can fail: seeds one fault at a time into copies of an assembled page
// (the report.js text is inlined verbatim) and expects report_browser_test.mjs to exit 1 with
// the matching message. Sources are not touched.
// Usage: node tests/browser/seed_faults.mjs FULL.html MINIMAL.html OUTDIR
import { readFileSync, writeFileSync } from "node:fs";
import { spawnSync } from "node:child_process";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const [full, minimal, out] = process.argv.slice(2);
if (!full || !minimal || !out) { console.error("usage: seed_faults.mjs FULL.html MINIMAL.html OUTDIR"); process.exit(2); }
const test = join(dirname(fileURLToPath(import.meta.url)), "report_browser_test.mjs");
const FAULTS = [
  ["slider binding removed", full, 'bind: { input: "range",', 'xbind: { input: "range",', "no range input"],
  ["slider range collapsed", full, "max: ts[ts.length - 1], step", "max: ts[0], step", "robots did not move"],
  ["replay filter ignores the slider", full, 'const now = "datum.t <= replay_t && replay_t < datum.t_next";',
    'const now = "datum.t <= 0 && 0 < datum.t_next";', "robots did not move"],
  ["robot layer filtered empty", full, 'name: "robots", data: { values: rf }, transform: [{ filter: now }],',
    'name: "robots", data: { values: rf }, transform: [{ filter: "datum.robot > 99" }],', 'mark "robots_marks" has no items'],
  ["COR field misnamed", full, 'encoding: { x: { field: "mean", type: "quantitative" } } },',
    'encoding: { x: { field: "cor_mean", type: "quantitative" } } },', 'mark "cor_mean_marks" has no items'],
  ["layer names not made unique", full, "const s = uniqueNames(Object.assign(", "const s = (Object.assign(",
    "time-window panels do not show different frames"],
  ["exception in a section", full, "const opt = arr(doc.optimality);", "const opt = arr(doc.optimality); opt.x.y = 1;",
    "render errors: optimality"],
  ["external fetch", full, "data: { values: [{ x: -h, y: h }] },", 'data: { url: "https://example.invalid/x.json" },', "external request"],
  ["rendered flag never set", full, 'document.body.dataset.rendered = "true";', "", "did not finish rendering"],
  ["not-run note dropped", minimal, 'return notRun(sec, "falsification", "no falsification in this report");', "return;",
    'section "falsification" has no "not run" note'],
];
let bad = 0;
for (const [name, page, from, to, expect] of FAULTS) {
  const html = readFileSync(page, "utf8");
  const n = html.split(from).length - 1;
  if (n !== 1) { console.error(`seed "${name}": pattern found ${n} times, expected once`); bad++; continue; }
  const seeded = join(out, "seeded.html");
  writeFileSync(seeded, html.split(from).join(to));
  const args = [test, seeded, join(out, "seeded.png")].concat(page === minimal ? ["--expect-minimal"] : []);
  const r = spawnSync(process.execPath, args, { encoding: "utf8", env: Object.assign({ REPORT_TEST_TIMEOUT_MS: "8000" }, process.env) });
  const msg = (r.stderr + r.stdout).trim().split("\n")[0];
  const ok = r.status === 1 && msg.includes(expect);
  if (!ok) bad++;
  console.log(`${ok ? "caught" : "MISSED"}: ${name} -> exit ${r.status}: ${msg.slice(0, 200)}`);
}
console.log(bad ? `seed_faults: ${bad} of ${FAULTS.length} seeded faults not caught` : `seed_faults: PASS, all ${FAULTS.length} seeded faults caught`);
process.exit(bad ? 1 : 0);
