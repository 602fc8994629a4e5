//! Plans the guide's task: touch both switches, then reach the goal.
//!
//! ```text
//! cargo run --release -p own-simulator -- [--in-order] [--svg PATH] [--json PATH]
//! ```
//!
//! Exit status 0 when the goal was reached, 2 when it was not, 1 on errors.

use own_simulator::{DIM, domain, sim, svg};
use pylic::plan::Planner;
use pylic::solve::{Bounds, Budget, Cmaes, CmaesOptions};
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut in_order = false;
    let (mut svg_path, mut json_path) = (None, None);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--in-order" => in_order = true,
            "--svg" => svg_path = args.next(),
            "--json" => json_path = args.next(),
            other => {
                eprintln!(
                    "unknown argument `{other}` (expected --in-order, --svg PATH, --json PATH)"
                );
                return ExitCode::FAILURE;
            }
        }
    }
    let domain = match domain(in_order) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    // SOLVE: CMA-ES within the velocity bounds; the planner stops after 200 000 simulator calls.
    let solver = Cmaes::new(CmaesOptions::default())
        .with_bounds(Bounds::uniform(DIM, -1.0, 1.0).expect("valid bounds"));
    let result = Planner::new(&domain, &solver)
        .budget(Budget::calls(200_000))
        .seed(0)
        .run(&[0.0; DIM])
        .expect("the start is valid");

    let events: Vec<&str> = result.best.events.iter().map(|e| e.name.as_str()).collect();
    println!(
        "{}: {:?} after {} simulator calls in {:.2} s; {} tree nodes; events {}; progress {:.2}",
        if result.solved() {
            "solved"
        } else {
            "not solved"
        },
        result.stop,
        result.calls,
        result.elapsed_s,
        result.tree.len(),
        events.join(" -> "),
        result.best_progress()
    );
    // The plan is a theta: run the plain simulator on it to see what it does.
    let world = sim::World::default();
    let outcome = sim::simulate(&world, result.theta());
    println!(
        "switches touched {:?}, goal reached {}, {} steps",
        outcome.pressed,
        outcome.reached,
        outcome.path.len() - 1
    );
    let json = || result.to_json().expect("results serialise");
    let files = [
        svg_path.map(|p| (p, svg(&world, &outcome))),
        json_path.map(|p| (p, json())),
    ];
    for (path, text) in files.into_iter().flatten() {
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    if result.solved() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    }
}
