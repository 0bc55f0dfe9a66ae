// Dev/test stand-in for the C++ assembly (reports/html/SCHEMA.md): template + vendor JS +
// report.js + the JSON document. Usage: node tests/browser/assemble.mjs FIXTURE.json OUT.html
import { readFileSync, writeFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const [fixture, out] = process.argv.slice(2);
if (!fixture || !out) { console.error("usage: assemble.mjs FIXTURE.json OUT.html"); process.exit(2); }
const html = join(dirname(fileURLToPath(import.meta.url)), "../../reports/html");
const read = (p) => readFileSync(join(html, p), "utf8");
const vendor = ["vega/build/vega.min.js", "vega-lite/build/vega-lite.min.js", "vega-embed/build/vega-embed.min.js"]
  .map((p) => read("node_modules/" + p) + "\n").join("");
// Every "<" as \u003c (only strings can hold one): the data can neither close the script tag
// nor open "<!--<script" (which would swallow the rest of the page).
const data = JSON.stringify(JSON.parse(readFileSync(fixture, "utf8"))).split("<").join("\\u003c");
// split/join, not String.replace: the inserted texts contain "$" patterns.
const page = read("report_template.html").split("/*@@VENDOR_JS@@*/").join(vendor)
  .split("/*@@REPORT_JS@@*/").join(read("report.js")).split("@@REPORT_DATA@@").join(data);
writeFileSync(out, page);
