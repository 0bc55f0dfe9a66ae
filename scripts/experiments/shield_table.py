#!/usr/bin/env python3
"""Issue 21's table from runs/shield_table/cells (see scripts/experiments/shield_table.sh)."""
import glob, os, re, sys

cells = sys.argv[1]
rows = {}
for f in sorted(glob.glob(os.path.join(cells, "*.rollout"))):
    name = os.path.basename(f)[: -len(".rollout")]
    text = open(f).read()
    col = open(f[: -len(".rollout")] + ".collisions").read()
    spe = open(f[: -len(".rollout")] + ".specs").read()
    m = re.search(r"(\d+) episode\(s\) of (.*) on (\S+): COR ([\d.]+), TOCR ([\d.]+)", text)
    shield = re.search(r"shield interventions ([\d.]+) % of robot-steps \((\d+) fallback\)", text)
    sev = re.search(r"info (\d+), warning (\d+), critical (\d+)", col)
    viol = re.search(r"FAIL: (\d+) \(episode, specification\) violations", spe)
    events = int(sev.group(2)) + int(sev.group(3)) if sev else None
    team = "tihdp (" + os.environ.get("POLICY", "policies/tihdp/policy.pt") + ")" if "learned" in m.group(2) else m.group(2).split(" ")[0]
    rows[(m.group(3), team, shield is not None)] = (
        float(m.group(4)), float(m.group(5)), events,
        int(viol.group(1)) if viol else (0 if "PASS" in spe else None),
        float(shield.group(1)) if shield else None, int(shield.group(2)) if shield else None,
        int(m.group(1)))
print("| scenario | team | shield | episodes | COR | TOCR | collision-gate events | safety violations | interventions | fallbacks | COR cost |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for (sc, team, sh), (cor, tocr, ev, vi, iv, fb, n) in sorted(rows.items()):
    base = rows.get((sc, team, False))
    cost = f"{base[0] - cor:+.3f}" if sh and base else ""
    print(f"| {sc} | {team} | {'on' if sh else 'off'} | {n} | {cor:.3f} | {tocr:.3f} | {ev} | {vi} | "
          f"{'' if iv is None else f'{iv:.2f} %'} | {'' if fb is None else fb} | {cost} |")
