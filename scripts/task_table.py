"""Prints a result file's per-task table: the time to solve of every task on every planner
seed, so that no per-task figure in BENCHMARKS.md or the README is typed by hand.

Usage: python3 scripts/task_table.py FILE [METHOD]   (from the repository root; METHOD
defaults to pylic)

One line per task (in task order), one column per seed: the row's time to solve in seconds
(`elapsed_s`), `-` for a row that did not solve, blank for a row the file does not hold; a
password row "solved" with the walls still closed is marked `(walls closed!)` and not counted.
A last line sums each seed's solved rows and gives the seed's total CPU and simulated steps, so
compute reads beside the counts. A task's label is its password (password locomotion), its
maze or its name, whichever the rows carry.
"""
import json
import sys

from rows import walls_closed_at_goal


def label(row):
    if isinstance(row.get("password"), list):
        return "-".join(map(str, row["password"]))
    return str(row.get("name", row.get("maze", "")))


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    path = sys.argv[1]
    method = sys.argv[2] if len(sys.argv) == 3 else "pylic"
    rows = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{number}: not a JSON row ({e})")
            if row.get("method", "pylic") == method:
                rows.append(row)
    if not rows:
        sys.exit(f"{path}: no rows of method {method}")
    seeds = sorted({r.get("seed") or 0 for r in rows})
    tasks = sorted({r["task"] for r in rows})
    cell = {(r["task"], r.get("seed") or 0): r for r in rows}
    print("| task | label | " + " | ".join(f"seed {s} (s)" for s in seeds) + " |")
    print("|--:|:--|" + "--:|" * len(seeds))
    for t in tasks:
        some = next(cell[(t, s)] for s in seeds if (t, s) in cell)
        values = []
        for s in seeds:
            r = cell.get((t, s))
            if r is None:
                values.append("")
            elif walls_closed_at_goal(r):
                values.append(f"{r['elapsed_s']:.1f} (walls closed!)")
            else:
                values.append(f"{r['elapsed_s']:.1f}" if r["solved"] else "-")
        print(f"| {t} | {label(some)} | " + " | ".join(values) + " |")
    totals = []
    for s in seeds:
        mine = [r for (t, k), r in cell.items() if k == s]
        closed = sum(walls_closed_at_goal(r) for r in mine)
        solved = sum(r["solved"] for r in mine) - closed
        cpu = sum(r.get("cpu_s") or 0.0 for r in mine)
        steps = sum(r.get("sim_steps") or 0 for r in mine)
        past = f", {closed} past closed walls" if closed else ""
        totals.append(f"**{solved}** of {len(mine)}{past} (CPU {cpu:.0f} s, {steps / 1e6:.1f} M steps)")
    print("| all | | " + " | ".join(totals) + " |")


main()
