//! Draws a benchmark maze and a bouncing solution (from `support/route_search.rs`) as SVG:
//! walls labelled with their obstacle index, start, goal region, the marble's path, and a dot
//! at every wall contact.
//!
//! ```text
//! cargo run --release -p marble-maze --example render_svg -- [seed] [out.svg]
//! ```
#[allow(unused_extern_crates)]
extern crate marble_maze_traced as marble_maze; // added by pylic-transpiler: the copy's library is renamed

#[path = "support/route_search.rs"]
mod route_search;

use std::fmt::Write as _;

use marble_maze::{DEFAULT_SEED, Maze, trajectory};

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let seed: u64 = args
        .next()
        .map(|a| a.parse().expect("seed must be a number"))
        .unwrap_or(DEFAULT_SEED);
    let out = args
        .next()
        .unwrap_or_else(|| format!("marble_maze_{seed}.svg"));
    let maze = Maze::generate(seed);
    let found = route_search::search(&maze, false, 4000, seed);
    let run = trajectory(&maze, &found.theta);
    std::fs::write(&out, render(&maze, &run))?;
    println!(
        "wrote {out}: seed {seed}, goal reached at step {:?}, {} contacts",
        run.goal_reached_at,
        run.collisions.len()
    );
    Ok(())
}

/// The SVG document; y points up in the maze and down in SVG, hence the flip.
fn render(maze: &Maze, run: &marble_maze::Trajectory<f64>) -> String {
    let scale = 80.0;
    let (_, hi) = maze.bounds();
    let pad = maze.wall_thickness;
    let (w, h) = ((hi[0] + 2.0 * pad) * scale, (hi[1] + 2.0 * pad) * scale);
    let x = |v: f64| (v + pad) * scale;
    let y = |v: f64| (hi[1] + pad - v) * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="gold" opacity="0.6"/>"#,
        x(maze.goal[0]),
        y(maze.goal[1]),
        maze.goal_radius * scale
    );
    for (i, o) in maze.obstacles.iter().enumerate() {
        let (lo, up) = (o.min(), o.max());
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="steelblue"/>"#,
            x(lo[0]),
            y(up[1]),
            (up[0] - lo[0]) * scale,
            (up[1] - lo[1]) * scale
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" font-family="sans-serif" fill="crimson" text-anchor="middle" dominant-baseline="middle">{i}</text>"#,
            x(o.center[0]),
            y(o.center[1])
        );
    }
    let points: Vec<String> = run
        .positions()
        .iter()
        .map(|p| format!("{:.1},{:.1}", x(p[0]), y(p[1])))
        .collect();
    let _ = writeln!(
        s,
        r#"<polyline points="{}" fill="none" stroke="purple" stroke-width="2"/>"#,
        points.join(" ")
    );
    for &(t, _) in &run.collisions {
        let p = run.states[t + 1].pos;
        let _ = writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="black"/>"#,
            x(p.x),
            y(p.y)
        );
    }
    let _ = writeln!(
        s,
        r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="purple" opacity="0.5"/>"#,
        x(maze.start[0]),
        y(maze.start[1]),
        maze.radius * scale
    );
    s.push_str("</svg>\n");
    s
}
