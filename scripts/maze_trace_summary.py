"""Summarises marble-maze planner results (`marble-maze --json FILE`): per run, the stop, time,
calls, nodes, the deepest solved node, the best progress and the events to the best node; then
SOLVE attempts, time and calls by event kind (goal or hit) and outcome, and why failed SOLVE
calls stopped. Usage: python3 scripts/maze_trace_summary.py maze1.json maze2.json ...
"""
import json, sys, collections
for f in sys.argv[1:]:
    d = json.load(open(f))
    r = d['result']
    nodes = r['tree']['nodes']
    agg = collections.defaultdict(lambda: [0, 0, 0.0, 0])  # attempts, solved, seconds, calls
    stops = collections.Counter()
    depth = 0
    for n in nodes:
        ev = n.get('event')
        kind = 'root' if ev is None else ('goal' if 'Goal' in ev else 'hit')
        for a in n.get('attempts', []):
            rep = a['report']
            solved = rep['stop'] == 'Success'
            k = (kind, solved)
            agg[k][0] += 1
            agg[k][2] += rep['elapsed_s']
            agg[k][3] += rep['calls']
            if not solved:
                stops[(kind, json.dumps(rep['stop']))] += 1
            if solved:
                depth = max(depth, n['depth'])
    unexplored = sum(1 for n in nodes if not n.get('attempts'))
    best = r['best']
    bestnode = nodes[best['node']]
    path = []
    x = bestnode
    while x.get('event') is not None:
        ev = x['event']
        path.append('goal' if 'Goal' in ev else 'hit %d@%d-%d' % (ev['Hit']['hit']['obstacle'], ev['Hit']['hit']['from'], ev['Hit']['hit']['to']))
        x = nodes[x['parent']]
    path.reverse()
    prog = max(p['progress'] for p in r['progress'])
    total = sum(v[2] for v in agg.values())
    print(f"{f}: {json.dumps(r['stop'])} {r['elapsed_s']:.1f} s, {r['calls']} calls, {len(nodes)} nodes ({unexplored} never solved-for), deepest solved depth {depth}, best progress {prog:.2f}, best path {path}")
    for (kind, solved), (n_, s_, t_, c_) in sorted(agg.items()):
        print(f"   {kind:4} {'solved' if solved else 'failed'}: {n_:4} attempts, {t_:6.1f} s ({100*t_/max(total,1e-9):3.0f}% of SOLVE time), {c_:6} calls")
    print("   failed stops:", dict(stops))
