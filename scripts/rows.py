"""What the result scripts share about a bench row."""


def walls_closed_at_goal(row):
    """A password row solved although its press order never entered the password (or, where
    recorded, the target reached before the walls opened): the robot got past closed walls,
    a simulator bug (BENCHMARKS.md, "Walls the robot climbed"). The docs' claim checker
    applies the same rule (`walls_closed_at_goal` in src/sweep/claims.rs): change both."""
    if not row["solved"] or not isinstance(row.get("password"), list):
        return False
    if "walls_closed_at_goal" in row:
        # the simulator's own verdict (Outcome::reached_with_walls_closed)
        return row["walls_closed_at_goal"]
    if "opened_at" in row:
        return row["opened_at"] is None or (row.get("reached_at") or 0) < row["opened_at"]
    p, w = row.get("presses") or [], row["password"]
    return not any(p[i : i + len(w)] == w for i in range(len(p) - len(w) + 1))
