//! Solutions of tasks 4-7 found by `examples/search_solutions.rs` (staged search, seed 1),
//! pinned so that a change to the physics or the tasks that makes a task unsolvable, or
//! changes its dynamics, is noticed.
//!
//! These solutions are knife-edge (the dynamics are chaotic): they are exact to the bit and
//! rapier2d is built with `enhanced-determinism`, so they replay on any platform, but after any
//! change to the simulator they need regenerating with
//! `cargo run -p marble-run --release --example search_solutions -- 40000 1 staged`.
#[allow(unused_extern_crates)]
extern crate marble_run_traced as marble_run; // added by pylic-transpiler: the copy's library is renamed

use marble_run::{simulate, task};

/// Task 4.
const TASK_4: [f64; 16] = [
    1.7430698126935327,
    8.234877212074357,
    -1.1456438202496977,
    8.437392234737574,
    3.8941102605334272,
    7.154865848280705,
    2.875283893507386,
    7.6807438799654335,
    7.839427082179059,
    6.111277396781061,
    3.920611860374625,
    6.372267754570574,
    0.0,
    0.0,
    0.0,
    0.0,
];

/// Task 5.
const TASK_5: [f64; 20] = [
    1.3265586425735099,
    8.539805923781364,
    -0.2714658315127507,
    9.401344304377846,
    2.873171772541544,
    6.1466098794175315,
    3.6568250657950414,
    7.217839419500693,
    5.6965364091799815,
    5.039006848545864,
    3.160654637734,
    6.553651187574269,
    6.578249500773245,
    4.342486170296763,
    8.862714916635266,
    5.073058484005464,
    0.0,
    0.0,
    0.0,
    0.0,
];

/// Task 6.
const TASK_6: [f64; 24] = [
    2.082722122806981,
    8.3741746763313,
    0.4304011811431687,
    8.817918174909284,
    3.700818039681329,
    7.288931409583262,
    1.223372008241027,
    8.643339279144696,
    5.213860091279292,
    4.783022689099194,
    7.631197403458923,
    5.009867920053343,
    7.147034423845863,
    3.914176841398873,
    9.013774998564719,
    4.787525842888659,
    4.0295261303084775,
    2.230432419253027,
    6.885370715565623,
    2.5438972473679087,
    0.0,
    0.0,
    0.0,
    0.0,
];

/// Task 7.
const TASK_7: [f64; 28] = [
    1.2348729177714923,
    9.014412784117635,
    -1.0125663335801685,
    10.285746876105616,
    4.130114554349848,
    6.855900429896787,
    1.334754973541617,
    6.692646516061635,
    6.181548599879102,
    4.56285474385648,
    3.5733203676941643,
    5.389758978192099,
    8.169074600609667,
    5.108796761510144,
    5.3220089574800475,
    4.626029320470706,
    7.9367461535503745,
    5.308611588079959,
    7.252490289644335,
    6.466156040626181,
    4.9346968886806515,
    2.7422143382220967,
    1.2335362953559033,
    3.68205421539627,
    0.0,
    0.0,
    0.0,
    0.0,
];

#[test]
fn found_solutions_solve_tasks_4_to_7() {
    let solutions: [(usize, &[f64]); 4] = [(4, &TASK_4), (5, &TASK_5), (6, &TASK_6), (7, &TASK_7)];
    for (n, theta) in solutions {
        let outcome = simulate(&task(n), theta);
        assert!(
            outcome.solved(),
            "task {n}: hit order {:?}",
            outcome.hit_order
        );
    }
}
