//! Evaluation allocates nothing on the hot path: streamed filters never, materialised ones
//! (nested filters, user functions of filtered traces) not once an [`Evaluator`] is warm.
//!
//! Counts allocations made by the current thread with a counting global allocator.

mod predicate_support;

use predicate_support::maze;
use pylic::predicate::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    (r, ALLOCATIONS.with(Cell::get) - before)
}

#[test]
fn evaluation_does_not_allocate_once_warm() {
    let tr = maze(200, 10, |t, i| {
        (t - 40).abs() as f64 * 0.1 + (i - 3).abs() as f64 - 0.5
    });
    let listing_2: Predicate<f64> = if_or(filter(
        input(),
        id("collision_check") & var("t").ge(0) & var("t").le(60) & var("i").eq(3),
    ));
    let bound = listing_2.clone().bind(&Schema::from_trace(&tr)).unwrap();

    // streamed: no allocation at all, even with a fresh evaluator
    for p in [&listing_2, &bound] {
        let (r, n) = allocations(|| p.robustness(&tr));
        assert_eq!(r, 0.5);
        assert_eq!(n, 0, "{p}");
        let (e, n) = allocations(|| p.evaluate(&tr));
        assert!(e.satisfied);
        assert_eq!(n, 0);
    }
    let streamed: Predicate<f64> =
        "last(filter(input, kind == \"return\"), x) > 1 && count(filter(input, i == 3)) > 2 || max_of(input, v) < 0"
            .parse()
            .unwrap();
    assert_eq!(allocations(|| streamed.robustness(&tr)).1, 0);

    // materialised: the first call grows the evaluator's buffers, later calls reuse them
    let mut fns = Functions::<f64>::new();
    fns.real("n", |t: TraceView<'_, f64>| t.len() as f64)
        .unwrap();
    fns.filter("odd", |_t: TraceView<'_, f64>, i| i % 2 == 1)
        .unwrap();
    let nested = Predicate::parse(
        r#"if_or(filter(filter(filter(input, kind == "if"), odd()), i == 3 && t <= 60)) && n(filter(input, id == "step")) > 100"#,
        &fns,
    )
    .unwrap();
    let mut ev = Evaluator::new();
    let first = ev.robustness(&nested, &tr);
    for _ in 0..3 {
        let (r, n) = allocations(|| ev.robustness(&nested, &tr));
        assert_eq!(r, first);
        assert_eq!(n, 0);
    }
    // and the evaluator serves other predicates without allocating either
    let (_, n) = allocations(|| ev.robustness(&listing_2, &tr));
    assert_eq!(n, 0);
}
