//! Walks the robot with constant strides and prints where its torso ends up, and the cost of a
//! step: `cargo run --release -p password-locomotion --example gait -- 1,1,-1,-1`.
#[allow(unused_extern_crates)]
extern crate password_locomotion_traced as password_locomotion; // added by pylic-transpiler: the copy's library is renamed

use password_locomotion::{simulate, task};
use std::time::Instant;

fn main() {
    let arg = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "1,1,-1,-1".into());
    let strides: Vec<f64> = arg
        .split(',')
        .map(|s| s.trim().parse().expect("strides are numbers"))
        .collect();
    assert_eq!(strides.len(), 4, "four strides, one per leg");
    let mut task = task(1);
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    task.hip_torque = env("HIP").unwrap_or(task.hip_torque);
    task.knee_torque = env("KNEE").unwrap_or(task.knee_torque);
    task.gait_period = env("PERIOD").unwrap_or(task.gait_period);
    task.knee_bias = env("BIAS").unwrap_or(task.knee_bias);
    task.knee_lag = env("LAG").unwrap_or(task.knee_lag);
    let theta = strides.repeat(task.segments());
    let start = Instant::now();
    let o = simulate(&task, &theta);
    let elapsed = start.elapsed().as_secs_f64();
    for t in (0..task.horizon).step_by(200) {
        println!(
            "t {:5.1} s  torso ({:6.3}, {:6.3}) height {:.3}",
            t as f64 * password_locomotion::TIMESTEP,
            o.path[t][0],
            o.path[t][1],
            o.height[t]
        );
    }
    let last = o.path.last().unwrap();
    println!(
        "end ({:.3}, {:.3}); presses {:?}; {:.1} us per step",
        last[0],
        last[1],
        o.presses,
        1e6 * elapsed / task.horizon as f64
    );
}
