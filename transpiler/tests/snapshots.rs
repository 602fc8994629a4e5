//! Snapshots of the transpiler's output on the paper's listings and on every rule family.
//! Stored under the workspace's `snapshots/`; review changes with `cargo insta review` or by
//! reading the `.snap.new` files.

use pylic_transpiler::{transpile_source, transpile_sources};
use std::path::Path;

fn check(name: &str, source: &str) {
    let out = transpile_source(source, Path::new(&format!("{name}.rs")), "")
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    syn::parse_file(&out.text).unwrap_or_else(|e| panic!("{name}: output does not re-parse: {e}"));
    let again = transpile_source(source, Path::new(&format!("{name}.rs")), "").unwrap();
    assert_eq!(out.text, again.text, "{name}: output is not deterministic");
    insta::with_settings!({
        snapshot_path => "../../snapshots",
        prepend_module_to_snapshot => false,
        omit_expression => true,
        description => source,
    }, {
        insta::assert_snapshot!(name, out.text);
    });
}

/// A whole crate (`(module, source)` per file), transpiled with its index so that loops may
/// skip iterations: the files' outputs, each under a `// file:` line.
fn check_crate(name: &str, files: &[(&str, &str)]) {
    let paths: Vec<String> = files.iter().map(|(m, _)| format!("{m}.rs")).collect();
    let input: Vec<(&Path, &str, &str)> = files
        .iter()
        .zip(&paths)
        .map(|((m, src), p)| (Path::new(p.as_str()), *m, *src))
        .collect();
    let out = transpile_sources(&input).unwrap_or_else(|e| panic!("{name}: {e}"));
    let again = transpile_sources(&input).unwrap();
    let mut text = String::new();
    for ((o, a), p) in out.iter().zip(&again).zip(&paths) {
        syn::parse_file(&o.text).unwrap_or_else(|e| panic!("{name}: {p} does not re-parse: {e}"));
        assert_eq!(o.text, a.text, "{name}: {p} is not deterministic");
        text.push_str(&format!("// file: {p}\n{}\n", o.text));
    }
    let description: String = files
        .iter()
        .map(|(m, src)| format!("// file: {m}.rs\n{src}"))
        .collect();
    insta::with_settings!({
        snapshot_path => "../../snapshots",
        prepend_module_to_snapshot => false,
        omit_expression => true,
        description => description,
    }, {
        insta::assert_snapshot!(name, text);
    });
}

/// Listing 1 as a crate of two files: with the crate read first, both loops keep the source's
/// body for the iterations a record filter keeps nothing of, with the IDs and names that the
/// body's records (its own `if`s and those of the physics functions it calls) may have.
/// `step_coll`'s `if` reads its parameter `i`, so both summaries bind `i`: a filter's `i == k`
/// cannot skip an obstacle here (the project's maze simulator reads no `i` in its callees).
#[test]
fn listing1_marble_crate() {
    check_crate(
        "listing1_marble_crate",
        &[
            (
                "physics",
                r#"
pub fn get_distance(state: &State, obstacle: &Obstacle) -> f64 {
    let d = obstacle.distance(state.pos);
    if d < state.radius { d - state.radius } else { d }
}

pub fn step_coll(state: &State, i: usize) -> State {
    let mut next = *state;
    if next.vel.dot(&NORMALS[i]) < 0.0 {
        next.vel = -next.vel;
    }
    next
}
"#,
            ),
            (
                "sim",
                r#"
use crate::physics::{get_distance, step_coll};

pub fn simulation(maze: &Maze, theta: &[f64]) -> State {
    let mut state = maze.s0();
    for t in 0..theta.len() / 2 {
        let mut new_state = state.step(theta[2 * t], theta[2 * t + 1]);
        for i in 0..maze.obstacles.len() {
            let v = get_distance(&new_state, &maze.obstacles[i]);
            if v < 0.0 { // ID: collision_check
                new_state = step_coll(&new_state, i);
            }
        }
        state = new_state;
    }
    state
}
"#,
            ),
        ],
    );
}

/// Listing 3 of the paper (compare with Listing 4).
#[test]
fn listing3_relu() {
    check(
        "listing3_relu",
        r#"
fn relu(x: f64) -> f64 {
    if x < 0.0 { // ID: col
        return 0.0;
    }
    x
}
"#,
    );
}

/// Listing 1 of the paper, in Rust.
#[test]
fn listing1_marble() {
    check(
        "listing1_marble",
        r#"
pub fn simulation<S: RealField + Copy>(maze: &Maze, theta: &[S]) -> State<S> {
    let mut state = maze.s0(); // initial state
    for t in 0..theta.len() / 2 {
        // Update state assuming no collisions
        let action = clip(theta[2 * t], theta[2 * t + 1]);
        let mut new_state = step_nocoll(&state, action);
        // Check for collisions
        for i in 0..maze.obstacles.len() {
            let v = get_distance(&new_state, &maze.obstacles[i]);
            if v < S::zero() { // ID: collision_check
                // If collided, adjust next state
                new_state = step_coll(&new_state, i);
            }
        }
        // Update state
        state = new_state;
    }
    state
}
"#,
    );
}

#[test]
fn boolean_nesting() {
    check(
        "boolean_nesting",
        r#"
fn f(a: f64, b: f64, c: bool, v: &[f64], i: usize) -> u8 {
    if a < b && (b < 1.0 || !c) {
        return 1;
    }
    if !(a > 0.0 && b > 0.0) || c && a == b {
        return 2;
    }
    if i < v.len() && v[i] > 0.0 {
        return 3;
    }
    if ((a < b)) {
        return 4;
    }
    if is_ready(a) || v.is_empty() {
        return 5;
    }
    0
}
"#,
    );
}

#[test]
fn comparisons() {
    check(
        "comparisons",
        r#"
fn f(x: f64, n: usize, s: &str, k: i32) {
    if x < 1.0 {}
    if x <= 1.0 {}
    if x > 1.0 {}
    if x >= 1.0 {}
    if x == 1.0 {}
    if x != 1.0 {}
    if n < 60 {}
    if s == "stop" {}
    if k >= -3 {}
    if x as i32 > k {}
}
"#,
    );
}

#[test]
fn else_if_chains() {
    check(
        "else_if_chains",
        r#"
fn grade(score: f64) -> char {
    let g = if score >= 90.0 {
        'A'
    } else if score >= 80.0 { // ID: grade_b
        'B'
    } else if score >= 70.0 {
        'C'
    } else {
        'F'
    };
    g
}
"#,
    );
}

#[test]
fn loops_with_continue_and_break() {
    check(
        "loops_with_continue_and_break",
        r#"
fn count(rows: &[Vec<i32>]) -> usize {
    let mut n = 0;
    'rows: for (r, row) in rows.iter().enumerate() {
        for &x in row {
            if x < 0 {
                continue 'rows;
            }
            if x == 0 {
                break;
            }
            n += r;
        }
    }
    let mut k = 10;
    while k > 0 {
        k -= 1;
    }
    n
}
"#,
    );
}

#[test]
fn early_returns_and_try() {
    check(
        "early_returns_and_try",
        r#"
fn first_big(v: &[f64], limit: f64) -> Option<usize> {
    for (i, x) in v.iter().enumerate() {
        if *x > limit {
            return Some(i);
        }
    }
    None
}

fn parse_sum(s: &str) -> Result<f64, std::num::ParseFloatError> {
    let mut total = 0.0;
    for part in s.split(',') {
        total += part.trim().parse::<f64>()?;
    }
    if total < 0.0 {
        return Ok(0.0);
    }
    Ok(total)
}

fn nothing(flag: bool) {
    if flag {
        return;
    }
    println!("went on");
}
"#,
    );
}

#[test]
fn methods_and_trait_impls() {
    check(
        "methods_and_trait_impls",
        r#"
struct Ball { x: f64, v: f64 }

impl Ball {
    fn step(&mut self, dt: f64) {
        self.x += self.v * dt;
        if self.x < 0.0 {
            self.v = -self.v;
        }
    }
    fn speed(&self) -> f64 {
        self.v.abs()
    }
}

trait Wall {
    fn hit(&self, b: &Ball) -> bool {
        b.x < self.position()
    }
    fn position(&self) -> f64;
}

impl PartialEq for Ball {
    fn eq(&self, other: &Ball) -> bool {
        if self.x != other.x {
            return false;
        }
        self.v == other.v
    }
}
"#,
    );
}

#[test]
fn generics() {
    check(
        "generics",
        r#"
fn clamp<T: PartialOrd + Copy>(x: T, lo: T, hi: T) -> T {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

fn norm<S: RealField + Copy>(v: &[S]) -> S {
    let mut acc = S::zero();
    for x in v {
        acc += *x * *x;
    }
    if acc > S::zero() { acc.sqrt() } else { acc }
}

fn iter_all<'a, I: Iterator<Item = &'a f64>>(it: I) -> impl Iterator<Item = f64> + 'a where I: 'a {
    it.map(|x| if *x < 0.0 { 0.0 } else { *x })
}
"#,
    );
}

#[test]
fn closures_and_nested_functions() {
    check(
        "closures_and_nested_functions",
        r#"
fn outer(v: Vec<f64>) -> Vec<f64> {
    fn inner(x: f64) -> f64 {
        if x > 1.0 { 1.0 } else { x }
    }
    let scale = |x: f64| -> f64 {
        if x < 0.0 {
            return 0.0;
        }
        x * 2.0
    };
    let parse = |s: &str| -> Result<f64, std::num::ParseFloatError> { Ok(s.parse::<f64>()? + 1.0) };
    let _ = parse("1");
    v.into_iter().map(scale).map(inner).filter(|x| *x != 0.5).collect()
}
"#,
    );
}

#[test]
fn match_if_let_while_and_loop() {
    check(
        "match_if_let_while_and_loop",
        r#"
fn f(o: Option<i32>, mut stack: Vec<i32>) -> i32 {
    let mut acc = 0;
    if let Some(x) = o {
        acc += x;
    } else if acc < 3 {
        acc = 3;
    }
    if let Some(y) = o && y > 2 {
        acc += y;
    }
    while let Some(top) = stack.pop() {
        acc += top;
    }
    loop {
        if acc > 100 {
            break;
        }
        acc *= 2;
    }
    match o {
        Some(z) if z > 0 => acc + z,
        _ => acc,
    }
}
"#,
    );
}

#[test]
fn constant_contexts_are_untouched() {
    check(
        "constant_contexts_are_untouched",
        r#"
const LIMIT: usize = if cfg!(debug_assertions) { 10 } else { 20 };
static TABLE: [u8; 3] = [1, 2, 3];
const fn pick(a: bool) -> u8 { if a { 1 } else { 2 } }
fn f() -> [u8; LIMIT] {
    let a = [0u8; { if LIMIT > 5 { LIMIT } else { 5 } }];
    let _ = a;
    [0; LIMIT]
}
enum E { A = if true { 1 } else { 2 } }
"#,
    );
}

#[test]
fn labels_with_captures() {
    check(
        "labels_with_captures",
        r#"
fn step(state: &mut State, boxes: &[Box2]) {
    for b in 0..boxes.len() { // ID: box_loop [state.t]
        let d = state.distance(&boxes[b]);
        // ID: box_hit [state.pos, d]
        if d < TOL && !state.hit[b] {
            state.hit[b] = true;
        }
    }
}
"#,
    );
}

/// FORLOOP's loop versioning: outermost loops run as in the source with no tape active; loops
/// nested in a versioned loop are not versioned again; loops that hold an item, a statement
/// macro outside the std allowlist, or a closure or async block are not versioned (a loop
/// nested in one may be); a closure's own loops are versioned on the closure's flag.
#[test]
fn loop_versioning() {
    check(
        "loop_versioning",
        r#"
fn versioned(v: &[Vec<f64>], out: &mut Vec<f64>) -> usize {
    let mut hits = 0;
    'rows: for row in v { // ID: row_loop
        for &x in row {
            if x < 0.0 { // ID: negative
                continue 'rows;
            }
            println!("{x}");
            debug_assert!(x.is_finite());
            hits += 1;
        }
        out.push(row.len() as f64);
    }
    #[cfg(feature = "extra")]
    for k in 0..3 {
        hits += k;
    }
    hits
}

fn with_item(v: &[f64]) -> f64 {
    let mut s = 0.0;
    for x in v {
        fn twice(y: f64) -> f64 { 2.0 * y }
        s += twice(*x);
    }
    s
}

fn with_macro(v: &[f64]) -> usize {
    let mut n = 0;
    for x in v {
        thread_local!(static SEEN: u8 = 0);
        for k in 0..3 {
            if *x > k as f64 {
                n += 1;
            }
        }
    }
    n
}

fn with_closure(v: &[f64]) -> Vec<Box<dyn Fn(f64) -> bool>> {
    let mut fs: Vec<Box<dyn Fn(f64) -> bool>> = Vec::new();
    for &x in v {
        fs.push(Box::new(move |y| y < x));
    }
    for x in v.iter().map(|x| x * 2.0) {
        if x > 1.0 {
            fs.clear();
        }
    }
    fs
}

fn closure_loops(v: &[f64]) -> impl Fn(f64) -> usize + '_ {
    move |lim| {
        let mut n = 0;
        for x in v {
            if *x < lim {
                n += 1;
            }
        }
        n
    }
}
"#,
    );
}
