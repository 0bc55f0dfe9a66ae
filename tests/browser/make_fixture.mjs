// Writes tests/browser/fixture_report.json: a realistic "tihdp-report" v1 document (SCHEMA.md)
// from a tiny deterministic kinematic model (3 robots push 4 discs; heavy is immovable).
// Usage: node tests/browser/make_fixture.mjs [OUT.json]
import { writeFileSync } from "node:fs";

let seed = 12345;
const rand = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
const gauss = () => Math.sqrt(-2 * Math.log(rand() + 1e-12)) * Math.cos(2 * Math.PI * rand());
const r3 = (v) => Math.round(v * 1000) / 1000;
const clampPM = (v, h) => Math.max(-h, Math.min(h, v));

const H = 4.0, DT = 0.1, STEPS = 400, STRIDE = 2, RR = 0.16, OR = 0.15, GR = 0.1;
const CLASSES = { light: ["L", 1], medium: ["M", 2], heavy: ["H", 4] };  // label, robots needed

function simulate(team, episode) {
  const robots = [[-3.0, -2.5, 0.3], [-3.2, 0.2, 0.0], [-2.8, 2.6, -0.4]].map(([x, y, th]) =>
    ({ x: x + 0.2 * gauss(), y: y + 0.2 * gauss(), theta: th, target: -1, prio: null }));
  const objects = [
    { cls: "light", x: -0.5, y: -2.0, gx: 3.0, gy: -2.8 },
    { cls: "light", x: 0.3, y: 2.2, gx: 3.1, gy: 3.0 },
    { cls: "medium", x: -0.8, y: 0.3, gx: 3.0, gy: 0.5 },
    { cls: "heavy", x: 1.2, y: -0.6, gx: 2.8, gy: -1.5 },
  ].map((o) => ({ ...o, x: o.x + 0.1 * gauss(), y: o.y + 0.1 * gauss(), delivered: false }));
  const order = team === "greedy" ? [0, 1, 3, 2] : [2, 0, 1, 3];
  const rf = [], of = [];
  for (let t = 0; t <= STEPS; t++) {
    // allocation: objects in priority order take the nearest free robots they need
    const free = new Set(robots.map((_, i) => i));
    robots.forEach((r) => { r.target = -1; r.prio = null; });
    order.forEach((k, rank) => {
      const o = objects[k];
      if (o.delivered) return;
      const need = Math.min(CLASSES[o.cls][1], 3);
      if (team !== "greedy" && free.size < need) return;
      const pick = [...free].sort((a, b) => Math.hypot(robots[a].x - o.x, robots[a].y - o.y) -
                                            Math.hypot(robots[b].x - o.x, robots[b].y - o.y))
        .slice(0, team === "greedy" ? 1 : need);
      pick.forEach((i) => {
        free.delete(i);
        robots[i].target = k;
        robots[i].prio = r3(Math.max(0.05, Math.min(1, 1 - 0.18 * rank - 0.002 * t + 0.03 * Math.sin(t / 9 + i))));
      });
    });
    if (t % STRIDE === 0 || t === STEPS) {
      robots.forEach((r, i) => rf.push({ t, time_s: r3(t * DT), robot: i, x: r3(r.x), y: r3(r.y),
        theta: r3(r.theta), target: r.target, priority: r.target < 0 || team === "greedy" ? null : r.prio }));  // greedy: no priority layer
      objects.forEach((o, k) => of.push({ t, time_s: r3(t * DT), object: k, x: r3(o.x), y: r3(o.y),
        delivered: o.delivered }));
    }
    // motion: robots go to the push point behind their object; objects move when enough push
    const pushing = objects.map(() => 0);
    robots.forEach((r, i) => {
      let tx = r.x, ty = r.y;
      if (r.target >= 0) {
        const o = objects[r.target], d = Math.hypot(o.gx - o.x, o.gy - o.y) || 1;
        const side = (i - 1) * 0.22;
        tx = o.x - (o.gx - o.x) / d * (OR + RR) - (o.gy - o.y) / d * side;
        ty = o.y - (o.gy - o.y) / d * (OR + RR) + (o.gx - o.x) / d * side;
        if (Math.hypot(tx - r.x, ty - r.y) < 0.12) pushing[r.target]++;
      }
      const dx = tx - r.x, dy = ty - r.y, dist = Math.hypot(dx, dy);
      if (dist > 1e-6) {
        const want = Math.atan2(dy, dx);
        let dth = want - r.theta;
        dth = Math.atan2(Math.sin(dth), Math.cos(dth));
        r.theta += Math.max(-0.35, Math.min(0.35, dth));
        const v = Math.min(0.5 * DT, dist);
        r.x = clampPM(r.x + v * Math.cos(r.theta), H - RR);
        r.y = clampPM(r.y + v * Math.sin(r.theta), H - RR);
      }
    });
    objects.forEach((o, k) => {
      if (o.delivered || pushing[k] < CLASSES[o.cls][1]) return;
      const dx = o.gx - o.x, dy = o.gy - o.y, d = Math.hypot(dx, dy), v = 0.3 * DT;
      if (d <= GR) { o.delivered = true; return; }
      o.x += dx / d * Math.min(v, d); o.y += dy / d * Math.min(v, d);
      robots.forEach((r) => { if (r.target === k) { r.x += dx / d * Math.min(v, d); r.y += dy / d * Math.min(v, d); } });
    });
  }
  return {
    scenario: "eval_2L1M1H_3R", team, episode, dt_s: DT, steps: STEPS, arena_half_extent_m: H,
    robot_radius_m: RR, object_radius_m: OR, goal_radius_m: GR, num_robots: 3, num_objects: 4,
    objects: objects.map((o, k) => ({ object: k, class: o.cls, label: CLASSES[o.cls][0],
      goal_x: o.gx, goal_y: o.gy })),
    robot_frames: rf, object_frames: of,
  };
}

const scenarios = ["eval_2L1M1H_3R", "eval_3L2M1H_4R", "eval_4L2M2H_6R"];
const teams = ["greedy", "prioritized", "oracle", "tihdp"];
const base = { greedy: 0.55, prioritized: 0.66, oracle: 0.83, tihdp: 0.74 };
const cells = [];
scenarios.forEach((s, si) => teams.forEach((team) => {
  const applicable = !(team === "tihdp" && si === 2);
  const m = base[team] - 0.05 * si + 0.02 * gauss(), w = 0.02 + 0.01 * rand();
  const tm = Math.max(0, (base[team] - 0.5) * 0.9 - 0.06 * si), tw = 0.04;
  cells.push(applicable ? { scenario: s, team, applicable, episodes: 128,
    cor: { mean: r3(m), lo: r3(m - w), hi: r3(m + w) },
    tocr: { mean: r3(tm), lo: r3(Math.max(0, tm - tw)), hi: r3(tm + tw) },
    completion_s: tm > 0.02 ? { mean: r3(30 + 4 * si - 6 * tm), lo: r3(29 + 4 * si - 6 * tm),
      hi: r3(31 + 4 * si - 6 * tm), n: Math.round(128 * tm) } : null }
    : { scenario: s, team, applicable, episodes: 0, cor: null, tocr: null, completion_s: null });
}));

const curve = (name, k, scale) => { let wall = 0; return { run: name, method: "tihdp", points: Array.from({ length: 40 }, (_, i) => ({
  iteration: i + 1, env_steps: (i + 1) * 32000, wall_s: r3(wall += scale * (1 + 0.1 * rand())),
  cor: r3(Math.min(0.95, k * (1 - Math.exp(-i / 9)) + 0.05 + 0.02 * gauss())),
  return_hi: r3(-6 + 5 * (1 - Math.exp(-i / 10)) + 0.2 * gauss()),
  return_lo: r3(-3 + 2.5 * (1 - Math.exp(-i / 12)) + 0.2 * gauss()) })) }; };

const optimality = ["greedy", "prioritized", "oracle"].map((team, ti) => ({
  scenario: "eval_2L1M1H_3R", team, decisions: 5120, optimal_share: [0.349, 0.58, 1][ti],
  agree_share: [0.61, 0.78, 1][ti],
  episodes: Array.from({ length: 24 }, (_, e) => {
    const done = rand() < [0.1, 0.35, 0.8][ti], mk = r3(28 + 3 * gauss());
    return { episode: e, heavy_robot_s: r3(Math.max(0, [31, 12, 0][ti] + 5 * gauss())),
      undermanned_robot_s: r3(Math.max(0, [25, 14, 1][ti] + 4 * gauss())),
      idle_robot_s: r3(Math.max(0, [3, 6, 4][ti] + 2 * gauss())), delivered: done ? 3 : 2,
      completion_s: done ? r3(mk + [9, 5, 0.5][ti] + Math.abs(2 * gauss())) : null, oracle_makespan_s: mk };
  }),
  coalition_errors: [{ kind: "immovable", count: [812, 240, 0][ti] },
    { kind: "undermanned", count: [640, 310, 4][ti] }, { kind: "overmanned", count: [12, 55, 2][ti] }],
}));

const kinds = ["robot_robot", "robot_object", "object_object", "wall"];
const events = [];
for (let i = 0; i < 37; i++) {
  const kind = kinds[Math.floor(rand() * rand() * 4)], depth = Math.abs(0.006 * gauss());
  events.push({ scenario: "eval_3L2M1H_4R", team: i % 3 ? "greedy" : "prioritized",
    episode: Math.floor(rand() * 64), time_s: r3(40 * rand()), kind,
    ...Object.fromEntries(["a", "b"].map((k, j) => [k, (kind === "wall" ? `robot ${i % 4} - wall +x`
      : kind === "robot_robot" ? `robot ${i % 4} - robot ${(i + 1) % 4}`
      : kind === "robot_object" ? `robot ${i % 4} - object ${i % 6}` : `object ${i % 6} - object ${(i + 2) % 6}`).split(" - ")[j]])),
    depth_m: r3(depth), clearance_m: r3(-depth), relative_speed_mps: r3(Math.abs(0.2 + 0.1 * gauss())),
    severity: depth > 0.008 ? "critical" : depth > 0.003 ? "warning" : "info" });
}
const clearance = [];
["greedy", "prioritized"].forEach((team) => ["robot_robot", "robot_object", "robot_wall"].forEach((pc, pi) => {
  for (let k = 0; k <= 80; k++) clearance.push({ scenario: "eval_3L2M1H_4R", team, pair_class: pc,
    time_s: r3(k * 0.5), min_clearance_m: r3(Math.max(-0.006, (0.45 - 0.1 * pi) * Math.exp(-k / 30) +
      0.04 * Math.sin(k / 5 + pi) + (team === "greedy" ? 0 : 0.03) + 0.01 * gauss())) });
}));

const specs = [
  { name: "robot_clearance", formula: "always (robot_robot_clearance_m >= 0.05)" },
  { name: "speed_limit", formula: "always (max_robot_speed_mps <= 0.6)" },
  { name: "eventually_deliver", formula: "eventually[0,40] (delivered_light >= 1)" }];
const summary = [], robustness = [];
specs.forEach((sp, si) => ["greedy", "prioritized"].forEach((team) => {
  const rs = Array.from({ length: 48 }, (_, e) => r3([0.06, 0.1, 0.8][si] + [0.04, 0.02, 0.5][si] * gauss() - (team === "greedy" ? 0.02 : 0)));
  rs.forEach((r, e) => robustness.push({ scenario: "eval_3L2M1H_4R", team, spec: sp.name, episode: e, robustness: r }));
  summary.push({ scenario: "eval_3L2M1H_4R", team, spec: sp.name, episodes: rs.length,
    violations: rs.filter((r) => r < 0).length, min_robustness: Math.min(...rs),
    mean_robustness: r3(rs.reduce((a, b) => a + b, 0) / rs.length) });
}));

const search = (method, drift, budget) => {
  let best = Infinity, first = null; const c = [];
  for (let i = 1; i <= budget; i++) {
    const r = r3(0.25 - drift * Math.log(i) + 0.05 * gauss());
    best = Math.min(best, r); if (best < 0 && first === null) first = i;
    c.push({ rollout: i, robustness: r, best: r3(best) });
  }
  return { method, first_violation: first, min_robustness: r3(best), curve: c };
};
const falsification = [
  { scenario: "eval_3L2M1H_4R", team: "greedy", spec: "robot_clearance", budget: 200,
    searches: [search("optimizer", 0.055, 200), search("random", 0.03, 200)],
    worst_case_file: "out/report/worst_case_0.yaml",
    worst_case: { robots: [{ x: -1.2, y: 0.4, theta: 0.2 }, { x: -0.9, y: 0.75, theta: -1.3 },
      { x: -2.5, y: -1.8, theta: 0.9 }, { x: -3.0, y: 2.2, theta: -0.5 }],
    objects: [{ x: 0.2, y: 0.6, goal_x: 3.0, goal_y: 0.8, class: "light" },
      { x: 0.8, y: -1.4, goal_x: 3.2, goal_y: -2.6, class: "light" },
      { x: -0.3, y: 2.1, goal_x: 2.9, goal_y: 3.1, class: "light" },
      { x: 1.1, y: 0.2, goal_x: 3.1, goal_y: -0.4, class: "medium" },
      { x: -0.6, y: -2.4, goal_x: 2.7, goal_y: -3.3, class: "medium" },
      { x: 1.9, y: 1.5, goal_x: 3.3, goal_y: 2.0, class: "heavy" }] } },
  { scenario: "eval_3L2M1H_4R", team: "prioritized", spec: "speed_limit", budget: 120,
    searches: [search("optimizer", 0.02, 120), search("random", 0.01, 120)],
    worst_case_file: null, worst_case: null },
];

const doc = {
  format: "tihdp-report", version: 1,
  meta: { generated_utc: "2026-12-21T01:00:00Z", command: "tihdp report --episodes 128 --seed 1 --out out/report",
    tool_version: "0.9.0 (git abc1234)", episodes: 128, seed: 1 },
  verdict: { overall: "fail", exit_code: 1, gates: [
    { name: "invariants", verdict: "pass", summary: "4 monitors, 0 violations; 3 of 4 proofs proved" },
    { name: "collisions", verdict: "fail", summary: `${events.length} events over 512 episodes` },
    { name: "specifications", verdict: "fail",
      summary: `${new Set(summary.filter((s) => s.violations > 0).map((s) => s.spec)).size} of 3 specifications violated` }] },
  table: { scenarios, teams, ceiling_team: "oracle", cells },
  learning_curves: [curve("tihdp", 0.8, 12.5), curve("tihdp_no_com", 0.65, 11.2)],
  trajectories: [simulate("oracle", 0), simulate("greedy", 3)],
  optimality,
  collisions: { episodes: 512, events, clearance },
  specifications: { specs, summary, robustness },
  falsification,
  invariants: {
    monitors: [
      { id: "I1", description: "priorities in [0, 1] and finite", checks: 51200, violations: 0 },
      { id: "I2", description: "at most one target per robot", checks: 51200, violations: 0 },
      { id: "I3", description: "delivered objects are never targeted", checks: 51200, violations: 0 },
      { id: "I4", description: "coalition size <= robots available", checks: 12800, violations: 0 },
      // markup in a string: the page must neither end its data block nor start an HTML comment here
      { id: "I5", description: "labels are text, not markup: </script><!--<script> & <b>", checks: 4, violations: 0 }],
    proofs: [
      { id: "P1", description: "projected priorities stay in the simplex", status: "proved", seconds: 0.12 },
      { id: "P2", description: "argmax target is unique under tie-break", status: "proved", seconds: 0.31 },
      { id: "P3", description: "k_phi in (0,1) keeps the update a contraction", status: "proved", seconds: 1.92 },
      { id: "P4", description: "no starvation for 8 robots, 12 objects", status: "unknown", seconds: 30.0 }] },
};
const out = process.argv[2] || new URL("./fixture_report.json", import.meta.url).pathname;
writeFileSync(out, JSON.stringify(doc) + "\n");
console.log(`wrote ${out}`);
