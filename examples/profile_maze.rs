//! Runs the instrumented marble maze many times with no tape active (for profilers):
//! `cargo run --release --example profile_maze -- [plain|untraced|traced] [runs]`.

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "untraced".to_string());
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let maze = marble_maze::Maze::default_case();
    let traced = marble_maze_traced::Maze::default_case();
    let theta: Vec<f64> = (0..maze.theta_len())
        .map(|k| ((k * 7919) % 200) as f64 / 100.0 - 1.0)
        .collect();
    let mut tracer = pylic::Tracer::<f64>::new();
    let mut acc = 0.0;
    for _ in 0..runs {
        acc += match mode.as_str() {
            "plain" => marble_maze::simulate::<f64>(&maze, &theta).pos.x,
            "traced" => {
                tracer
                    .run(|| marble_maze_traced::simulate::<f64>(&traced, &theta))
                    .pos
                    .x
            }
            _ => marble_maze_traced::simulate::<f64>(&traced, &theta).pos.x,
        };
    }
    println!("{acc}");
}
