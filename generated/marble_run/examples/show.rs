//! Runs one episode and draws it as ASCII art.
//!
//! `cargo run -p marble-run --release --example show -- <task> [theta...]`
//! (theta as numbers, commas and brackets allowed, so a printed theta can be pasted; missing
//! entries are NaN, which puts a platform at the scene centre).
#[allow(unused_extern_crates)]
extern crate marble_run_traced as marble_run; // added by pylic-transpiler: the copy's library is renamed

use marble_run::{simulate, task};

const COLS: usize = 96;
const ROWS: usize = 40;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(1, |a| a.parse().expect("task number"));
    let task = task(n);
    let mut theta: Vec<f64> = args[1.min(args.len())..]
        .iter()
        .flat_map(|a| {
            a.split([',', '[', ']', ' '])
                .map(str::to_string)
                .collect::<Vec<_>>()
        })
        .filter(|a| !a.is_empty())
        .map(|a| a.parse().expect("theta entry"))
        .collect();
    theta.resize(task.theta_len(), f64::NAN);
    let outcome = simulate(&task, &theta);

    let b = task.bounds;
    let cell = |x: f64, y: f64| -> Option<(usize, usize)> {
        let c = ((x - b.x_min) / (b.x_max - b.x_min) * COLS as f64).floor();
        let r = ((b.y_max - y) / (b.y_max - b.y_min) * ROWS as f64).floor();
        (c >= 0.0 && r >= 0.0 && c < COLS as f64 && r < ROWS as f64)
            .then_some((r as usize, c as usize))
    };
    let mut grid = vec![vec![' '; COLS]; ROWS];
    for p in &outcome.platforms {
        for i in 0..=200 {
            let t = f64::from(i) / 200.0;
            if let Some((r, c)) = cell(p[0] + t * (p[2] - p[0]), p[1] + t * (p[3] - p[1])) {
                grid[r][c] = '=';
            }
        }
    }
    for (i, bx) in task.boxes.iter().enumerate() {
        let [cx, cy] = bx.center;
        let [hx, hy] = bx.half_extents;
        for ix in 0..=20 {
            for iy in 0..=4 {
                let x = cx - hx + 2.0 * hx * f64::from(ix) / 20.0;
                let y = cy - hy + 2.0 * hy * f64::from(iy) / 4.0;
                if let Some((r, c)) = cell(x, y) {
                    grid[r][c] = if outcome.hit[i] { '#' } else { 'O' };
                }
            }
        }
    }
    for p in &outcome.path {
        if let Some((r, c)) = cell(p[0], p[1])
            && grid[r][c] == ' '
        {
            grid[r][c] = '.';
        }
    }
    println!("task {n} {}: {}", task.name, task.description);
    for row in grid {
        println!("|{}|", row.into_iter().collect::<String>());
    }
    println!("hit_order {:?}", outcome.hit_order);
    println!("platforms {:?}", outcome.platforms);
    println!("steps {} end {:?}", outcome.path.len(), outcome.path.last());
}
