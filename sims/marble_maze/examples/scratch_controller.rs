use marble_maze::*;

fn run(maze: &Maze, kp: f64, kd: f64, look: usize) -> (Option<usize>, usize, Vec<f64>) {
    let path = maze.cell_path();
    let wps = maze.waypoints();
    let mut theta = vec![0.0; maze.theta_len()];
    let mut state = State::<f64>::initial(maze);
    let mut k = 0usize;
    let mut first_coll = None;
    let mut ncoll = 0;
    for t in 0..maze.horizon {
        if let Some(c) = maze.cell_of([state.pos.x, state.pos.y]) {
            if let Some(j) = path.iter().position(|&p| p == c) { if j > k { k = j; } }
        }
        let tgt = wps[(k + look).min(wps.len() - 1)];
        let ax = kp * (tgt[0] - state.pos.x) - kd * state.vel.x;
        let ay = kp * (tgt[1] - state.pos.y) - kd * state.vel.y;
        theta[2 * t] = ax; theta[2 * t + 1] = ay;
        let mut ns = step_nocoll(maze, &state, clip(ax, ay));
        for i in 0..maze.obstacles.len() {
            if get_distance(&ns, &maze.obstacles[i]) < 0.0 { ns = step_coll(maze, &ns, i); ncoll += 1; if first_coll.is_none() { first_coll = Some(t); } }
        }
        if goal_distance(maze, &ns) < maze.goal_radius && !ns.reached { ns.reached = true; return (Some(t), ncoll, theta); }
        state = ns;
    }
    let _ = first_coll;
    (None, ncoll, theta)
}

fn score(maze: &Maze, th: &[f64], free: bool) -> f64 {
    let tr = trajectory(maze, th);
    let end = tr.goal_reached_at.unwrap_or(usize::MAX);
    if free && tr.collisions.iter().any(|c| c.0 <= end) { return 1e9; }
    match tr.goal_reached_at { Some(t) => t as f64, None => maze.horizon as f64 + goal_distance(maze, tr.final_state()) }
}

fn climb(maze: &Maze, th0: &[f64], free: bool, iters: usize, seed: u64) -> f64 {
    let mut rng = SplitMix64::new(seed);
    let mut th = th0.to_vec();
    for x in th.iter_mut() { *x = x.clamp(-1.0, 1.0); }
    let mut best = score(maze, &th, free);
    for _ in 0..iters {
        let mut cand = th.clone();
        let len = 1 + rng.below(20);
        let a = rng.below(maze.horizon);
        let sx = rng.uniform(-0.5, 0.5); let sy = rng.uniform(-0.5, 0.5);
        for t in a..(a+len).min(maze.horizon) { cand[2*t] = (cand[2*t]+sx).clamp(-1.0,1.0); cand[2*t+1] = (cand[2*t+1]+sy).clamp(-1.0,1.0); }
        let sc = score(maze, &cand, free);
        if sc <= best { best = sc; th = cand; }
    }
    best * maze.dt
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut cfg = MazeConfig::default();
    if args.len() >= 4 { cfg.max_thrust = args[0]; cfg.drag = args[1]; cfg.dt = args[2]; cfg.horizon = args[3] as usize; }
    if args.len() >= 6 { cfg.goal_moves = args[4] as usize; cfg.radius = args[5]; }
    let mut vmax: f64 = 0.0;
    let mut solved_any = 0; let mut solved_free = 0;
    for seed in 1..=25u64 {
        let maze0 = Maze::generate_with(seed, &cfg);
        if !maze0.straight_line_blocked() { println!("seed {seed} unblocked"); }
        let maze = Maze::generate_with(seed, &cfg);
        let mut best: Option<(usize, usize, f64, f64, usize)> = None;
        let mut best_free: Option<(usize, f64, f64, usize)> = None;
        let mut bth = vec![]; let mut fth = vec![];
        for kp in [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 20.0, 100.0] {
            for kd in [0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0] {
                for look in 1..=3 {
                    let (t, nc, th) = run(&maze, kp, kd, look);
                    for s in trajectory(&maze, &th).states { vmax = vmax.max(s.vel.norm()); }
                    if let Some(t) = t {
                        if best.is_none_or(|b| t < b.0) { best = Some((t, nc, kp, kd, look)); bth = th.clone(); }
                        if nc == 0 && best_free.is_none_or(|b| t < b.0) { best_free = Some((t, kp, kd, look)); fth = th.clone(); }
                    }
                }
            }
        }
        let cb = if bth.is_empty() { -1.0 } else { climb(&maze, &bth, false, 4000, seed) };
        let cf = if fth.is_empty() { -1.0 } else { climb(&maze, &fth, true, 4000, seed) };
        println!("   climbed bounce {cb:.2} free {cf:.2}");
        if best.is_some() { solved_any += 1; }
        if best_free.is_some() { solved_free += 1; }
        println!("seed {seed:2} cells {:2} best {:?} free {:?}", maze.cell_path().len(), best.map(|b| (b.0 as f64*cfg.dt, b.1)), best_free.map(|b| b.0 as f64*cfg.dt));
    }
    println!("solved {solved_any} collision-free {solved_free} vmax {vmax}");
}
