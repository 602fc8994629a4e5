//! The guide's promises: the instrumented copy behaves as the plain simulator, the labels are
//! on the trace, and the planner solves the task with both GROWs.

use own_simulator::{DIM, domain, sim, sim_traced};
use pylic::plan::Planner;
use pylic::solve::{Bounds, Budget, Cmaes, CmaesOptions};

#[test]
fn the_copy_behaves_as_the_plain_simulator_and_records_the_labels() {
    let theta: Vec<f64> = (0..DIM).map(|k| ((k * 7) % 5) as f64 / 2.0 - 1.0).collect();
    let plain = sim::simulate(&sim::World::default(), &theta);
    let (traced, trace) =
        pylic::trace::<f64, _>(|| sim_traced::simulate(&sim_traced::World::default(), &theta));
    assert_eq!(plain.path, traced.path);
    assert_eq!(plain.pressed, traced.pressed);
    let presses = trace.with_id("switch_press").count();
    assert_eq!(presses, 2 * (plain.path.len() - 1));
    assert!(trace.with_id("goal_reached").next().is_some());
}

#[test]
fn the_planner_touches_both_switches_then_reaches_the_goal() {
    let solver =
        Cmaes::new(CmaesOptions::default()).with_bounds(Bounds::uniform(DIM, -1.0, 1.0).unwrap());
    for in_order in [false, true] {
        let d = domain(in_order).unwrap();
        let result = Planner::new(&d, &solver)
            .budget(Budget::calls(200_000))
            .run(&[0.0; DIM])
            .unwrap();
        assert!(result.solved(), "in_order {in_order}: {:?}", result.stop);
        let outcome = sim::simulate(&sim::World::default(), result.theta());
        assert!(outcome.reached && outcome.pressed == [true, true]);
    }
}
