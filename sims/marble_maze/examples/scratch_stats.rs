use marble_maze::*;
fn main() {
    for seed in 0..=40u64 {
        let m = Maze::generate(seed);
        let dx = m.goal[0]-m.start[0]; let dy = m.goal[1]-m.start[1]; let n = (dx*dx+dy*dy).sqrt();
        let mut th = vec![0.0; m.theta_len()];
        for t in 0..m.horizon { th[2*t] = dx/n*10.0; th[2*t+1] = dy/n*10.0; }
        let tr = trajectory(&m, &th);
        let mut th2 = vec![0.0; m.theta_len()];
        for t in 0..m.horizon { th2[2*t] = dx/n; th2[2*t+1] = dy/n; }
        let tr2 = trajectory(&m, &th2);
        println!("seed {seed}: goal {:?} obstacles {} blocked {} straight-thrust reached {:?} {:?} ", m.goal_cell, m.obstacles.len(), m.straight_line_blocked(), tr.goal_reached_at, tr2.goal_reached_at);
    }
}
