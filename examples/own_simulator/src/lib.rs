//! The code of the guide "Plan on your own simulator" (`docs/own_simulator.md`): a small
//! simulator of one's own (`sim`), its instrumented copy (`sim_traced`, written into `OUT_DIR`
//! by `build.rs`), the planning domain as text predicates, and a picture of the result.

pub mod sim;

/// The instrumented copy of [`sim`]: the same code, recording every `if`, `for` and `return` on
/// the tape when it runs under `pylic::trace`.
pub mod sim_traced {
    include!(concat!(env!("OUT_DIR"), "/sim.rs"));
}

use pylic::plan::{TextDomain, TextError};

/// Number of planned coordinates: a velocity pair per segment.
pub const DIM: usize = 2 * sim::SEGMENTS;

/// The events: touching each switch (the labelled `if` in the switch loop, with its loop
/// variable `i`).
pub const EVENTS: [(&str, &str); 2] = [
    (
        "switch_0",
        r#"if_or(filter(input, id == "switch_press" && i == 0 && t <= 40))"#,
    ),
    (
        "switch_1",
        r#"if_or(filter(input, id == "switch_press" && i == 1 && t <= 70))"#,
    ),
];

/// The goal: the labelled `if open && g < RADIUS` holds at some step.
pub const GOAL: &str = r#"if_or(filter(input, id == "goal_reached"))"#;

/// Runs the instrumented simulator on the default world (what the planner traces).
pub fn run_traced(theta: &[f64]) {
    let _ = sim_traced::simulate(&sim_traced::World::default(), theta);
}

/// The domain's type: a [`TextDomain`] over [`run_traced`].
pub type Domain = TextDomain<fn(&[f64])>;

/// The planning domain: the two switch events and the goal, on the instrumented simulator.
/// `in_order` makes GROW offer the events one after the other, as listed; otherwise it offers
/// every event not yet happening, then the goal.
pub fn domain(in_order: bool) -> Result<Domain, TextError> {
    let mut d = TextDomain::new(run_traced as fn(&[f64]), &[0.0; DIM]);
    for (name, text) in EVENTS {
        d = d.event(name, text)?;
    }
    d = d.goal(GOAL)?;
    Ok(if in_order { d.in_order() } else { d })
}

/// An SVG picture of a run: the switches (filled once touched), the goal (filled once
/// reached) and the robot's path.
pub fn svg(world: &sim::World, outcome: &sim::Outcome) -> String {
    let (x0, y0, scale) = (-1.0, 3.0, 100.0);
    let px = |p: (f64, f64)| ((p.0 - x0) * scale, (y0 - p.1) * scale);
    let mut s = String::from(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"600\" viewBox=\"0 0 600 600\">\n<rect width=\"600\" height=\"600\" fill=\"white\"/>\n",
    );
    let circle = |s: &mut String, c: (f64, f64), colour: &str, filled: bool, label: &str| {
        let (cx, cy) = px(c);
        let fill = if filled { colour } else { "none" };
        s.push_str(&format!(
            "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{:.1}\" fill=\"{fill}\" stroke=\"{colour}\" stroke-width=\"3\"/>\n<text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"16\">{label}</text>\n",
            sim::RADIUS * scale,
            cx + 35.0,
            cy + 5.0
        ));
    };
    for (i, &c) in world.switches.iter().enumerate() {
        circle(
            &mut s,
            c,
            "#d95f02",
            outcome.pressed[i],
            &format!("switch {i}"),
        );
    }
    circle(&mut s, world.goal, "#1b9e77", outcome.reached, "goal");
    let points: Vec<String> = outcome
        .path
        .iter()
        .map(|&p| {
            let (x, y) = px(p);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    s.push_str(&format!(
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#7570b3\" stroke-width=\"2\"/>\n</svg>\n",
        points.join(" ")
    ));
    s
}
