"""Summarises password-locomotion planner results (`password-locomotion --json FILE`): the run's
stop, time and calls, then every node the planner tried, in the order GROW added them (node ids; the
path of presses to the node, each attempt's calls, time and outcome), and last the
calls by event kind and outcome, so a reader sees where the budget went.

Usage: python3 scripts/password_tree_summary.py run1.json run2.json ...
"""
import collections
import json
import sys


def describe(nodes, node):
    """The presses from the root to `node` and the node's own event."""
    path = []
    x = node
    while x.get("event") is not None:
        ev = x["event"]
        path.append(f"press {ev['Press']['button']}" if "Press" in ev else "goal")
        x = nodes[x["parent"]]
    return " > ".join(reversed(path)) or "root"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for f in sys.argv[1:]:
        r = json.load(open(f))["result"]
        nodes = r["tree"]["nodes"]
        print(f"{f}: {json.dumps(r['stop'])}, {r['elapsed_s']:.1f} s, {r['calls']} calls, {len(nodes)} nodes")
        tried = [n for n in nodes if n.get("attempts")]
        agg = collections.defaultdict(lambda: [0, 0, 0.0])  # attempts, calls, seconds
        for n in tried:
            kind = "goal" if "Goal" in n["event"] else "press"
            for a in n["attempts"]:
                rep = a["report"]
                ok = rep["stop"] == "Success"
                agg[(kind, ok)][0] += 1
                agg[(kind, ok)][1] += rep["calls"]
                agg[(kind, ok)][2] += rep["elapsed_s"]
                print(
                    f"  {describe(nodes, n):<40} {'solved' if ok else 'failed'}: {rep['calls']:>4} calls,"
                    f" {rep['elapsed_s']:6.1f} s, best rho {'none' if rep['best_rho'] is None else format(rep['best_rho'], '+.3f')}, stop {json.dumps(rep['stop'])}"
                )
        for (kind, ok), (attempts, calls, seconds) in sorted(agg.items()):
            print(f"  {kind} {'solved' if ok else 'failed'}: {attempts} attempts, {calls} calls, {seconds:.1f} s")


main()
