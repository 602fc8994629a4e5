"""Prints the README's "Results at a glance" table from the bench result files, so that no
count, budget or load in it is typed by hand.

Usage: python3 scripts/results_glance.py            (from the repository root; prints the table)
       python3 scripts/results_glance.py --fix README.md   (replaces the table in the file)

Each row is (case study, label, file, method): the rows of `file` whose `method` matches (a
file written before the sweep harness names no method: its rows are the planner's). Solved is
over task x planner seed (a password row that reached the target past closed walls, a
simulator bug fixed on 2026-12-17, is not counted); time is the median time to solve over the solved rows; load is the
range of the 1-minute load average at the start and end of the rows (older files record one
`load` per row), as `sweep load` prints it. Compute is the median over all rows (solved or
not) of each row's process CPU time and simulated physics steps, so methods compare on work
done as well as on wall time (a password SAC row's are an equal share of its seed's one
multitask run) ("not recorded" where a file predates the field).

Every count, median and load range is followed by its claim marker (an HTML comment naming the
file and method), so `cargo test` (tests/doc_claims.rs) fails when the README's table is not
what the files hold; `sweep claims --fix README.md` rewrites such figures in place.
"""
import json
import statistics

from rows import walls_closed_at_goal

ROWS = [
    ("marble maze, benchmark 1-25", "Pylic (the paper's)", "results/marble_maze_pylic_benchmark.jsonl", "pylic"),
    ("marble maze, held-out 101-125", "Pylic (the paper's)", "results/marble_maze_pylic_heldout.jsonl", "pylic"),
    ("marble maze, benchmark 1-25", "Pylic-guided (route)", "results/marble_maze_guided_dense_benchmark.jsonl", "pylic-guided"),
    ("marble maze, held-out 101-125", "Pylic-guided (route)", "results/marble_maze_guided_dense_heldout.jsonl", "pylic-guided"),
    ("marble maze, benchmark 1-25", "CEM-MPC, the paper's sparse reward", "results/marble_maze_cem_sparse_60s.jsonl", "cem"),
    ("marble maze, held-out 101-125", "CEM-MPC, the paper's sparse reward", "results/marble_maze_cem_sparse_heldout_60s.jsonl", "cem"),
    ("marble maze, benchmark 1-25", "CEM-MPC, dense route reward", "results/marble_maze_guided_dense_benchmark.jsonl", "cem-dense"),
    ("marble maze, held-out 101-125", "CEM-MPC, dense route reward", "results/marble_maze_guided_dense_heldout.jsonl", "cem-dense"),
    ("marble maze, benchmark 1-25", "SAC, the paper's sparse reward", "results/marble_maze_sac_60s_quiet.jsonl", "sac"),
    ("marble maze, held-out 101-125", "SAC, the paper's sparse reward", "results/marble_maze_sac_heldout_60s.jsonl", "sac"),
    ("password locomotion, legged robot", "Pylic (the paper's), 2 m walls, restarts on an exhausted tree, a goal behind closed walls tried once", "results/password_locomotion_legged_pylic_300s_closed_goals_once.jsonl", "pylic"),
    ("password locomotion, legged robot", "CEM-MPC, the paper's shaped reward, 2 m walls", "results/password_locomotion_legged_cem_300s_sparse_mass.jsonl", "cem"),
    ("password locomotion, legged robot", "SAC, the paper's shaped reward, one policy trained across the 15 passwords per seed (time: of that shared run), 2 m walls", "results/password_locomotion_sac_300s.jsonl", "sac"),
    ("password locomotion, legged robot", "Pylic, the named variant retry-closed-goals (the default until 2026-12-21's evening: goals behind closed walls retried like any failed node), 2 m walls", "results/password_locomotion_legged_pylic_300s_restart.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic, the named variants retry-closed-goals and stop-when-exhausted (the default until 2026-12-21: no restart), 2 m walls", "results/password_locomotion_legged_pylic_300s_sparse_mass.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic, the named variant free-press-segment (the parent's press segment freed, its press kept), 2 m walls", "results/password_locomotion_legged_pylic_300s_free_press_segment.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic, the named variants free-press-segment and retry-open-goals (goals behind closed walls never retried), 2 m walls", "results/password_locomotion_legged_pylic_300s_free_press_segment_retry_open_goals.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic, the named variants free-press-segment and retry-open-goals with SOLVE's earlier rounds (each solved press asked 50 steps earlier, 4 rounds of 60 calls), 2 m walls", "results/password_locomotion_legged_pylic_300s_fps_rog_earlier50x4.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic (the paper's), 2 m walls, before the rapier3d patch (2026-12-17; the same physics, bit for bit, slower)", "results/password_locomotion_legged_pylic_300s_opengoal300.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic (the paper's), 2 m walls, every goal capped at 100 calls (the default until 2026-12-17)", "results/password_locomotion_legged_pylic_300s_goal100_w500.jsonl", "pylic"),
    ("password locomotion, legged robot", "Pylic (the paper's), 2 m walls, 300-step window, no goal cap", "results/password_locomotion_legged_pylic_300s.jsonl", "pylic"),
    ("password locomotion, legged robot", "CEM-MPC, the paper's shaped reward, 2 m walls, before the rapier3d patch (2026-12-17)", "results/password_locomotion_legged_cem_300s.jsonl", "cem"),
    ("marble run", "Pylic (the paper's)", "results/marble_run_pylic_60s.jsonl", "pylic"),
    ("marble run", "Pylic-guided (deadlines)", "results/marble_run_pylic_60s.jsonl", "pylic-guided"),
    ("marble run", "CMA-ES, whole problem", "results/marble_run_baselines_60s.jsonl", "cmaes"),
    ("marble run", "CEM-MPC", "results/marble_run_baselines_60s.jsonl", "cem"),
]


def rows_of(path, method):
    try:
        lines = [json.loads(l) for l in open(path) if l.strip()]
    except FileNotFoundError:
        return None
    return [r for r in lines if r.get("method", "pylic") == method]


def cpu_per_row(rows):
    """Each row's CPU seconds. A password SAC row (`sac_run_tasks`) shares one multitask run
    with the other rows of its seed and budget, and the row that started the run carries its
    CPU: each such row gets an equal share of its run's rows' CPU (as its `sim_steps` is an
    equal share of the run's steps)."""
    def run(r):
        return (r.get("seed"), r.get("budget")) if r.get("sac_run_tasks") else None

    runs = {}
    for r in rows:
        if run(r) is not None:
            runs.setdefault(run(r), []).append(r["cpu_s"])
    timed = [r for r in rows if isinstance(r.get("cpu_s"), (int, float))]
    return [r["cpu_s"] if run(r) is None else sum(runs[run(r)]) / len(runs[run(r)]) for r in timed]


HEADER = "| case study | method | solved (task x seed) | seeds | budget | time to solve, median (s) | CPU per row, median (s) | sim steps per row, median | load | file |"


def table():
    """The table's lines."""
    out = []
    print = out.append  # noqa: A001 (the lines below were written as prints)
    print(HEADER)
    print("|---|---|---:|---|---:|---:|---:|---:|---|---|")
    for case, label, path, method in ROWS:
        rows = rows_of(path, method)
        if not rows:
            continue
        solved = [r for r in rows if r["solved"] and not walls_closed_at_goal(r)]
        seeds = sorted({r.get("seed", 0) if r.get("seed") is not None else 0 for r in rows})
        budgets = sorted({r.get("budget") or f"{r['budget_s']:g}s" for r in rows})
        loads = [
            x
            for r in rows
            for x in (r.get("load_start"), r.get("load_end"), r.get("load"))
            if isinstance(x, (int, float))
        ]
        median = statistics.median(r["elapsed_s"] for r in solved) if solved else None
        cpu = cpu_per_row(rows)
        steps = [r["sim_steps"] for r in rows if isinstance(r.get("sim_steps"), int)]
        cpu = f"{statistics.median(cpu):.1f}" if len(cpu) == len(rows) else "not recorded"
        steps = f"{statistics.median(steps):,.0f}" if len(steps) == len(rows) else "not recorded"
        # each figure carries its claim marker, which `cargo test` checks (tests/doc_claims.rs)
        cite = f"{path} method={method} -->"
        median = "-" if median is None else f"{median:.2f}<!-- median {cite}"
        loads = f"{min(loads):.1f} to {max(loads):.1f}<!-- load {cite}" if loads else "not recorded"
        print(
            f"| {case} | {label} | **{len(solved)}** of {len(rows)}<!-- solved {cite} | {','.join(map(str, seeds))} "
            f"| {'/'.join(budgets)} | {median} | {cpu} | {steps} | {loads} | `{path}` |"
        )
    return out


def fix(path):
    """Replaces the table in `path` (from its header line to the first line not in a table)."""
    lines = open(path).read().split("\n")
    start = next((k for k, l in enumerate(lines) if l.startswith(HEADER)), None)
    if start is None:
        raise SystemExit(f"{path}: no line starts with the table's header")
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    lines[start:end] = table()
    open(path, "w").write("\n".join(lines))


def main():
    import sys

    if sys.argv[1:2] == ["--fix"] and len(sys.argv) == 3:
        fix(sys.argv[2])
    elif len(sys.argv) == 1:
        print("\n".join(table()))
    else:
        raise SystemExit("usage: results_glance.py [--fix FILE]")


main()
