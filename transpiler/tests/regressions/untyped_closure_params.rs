//! Found on parry2d (`utils/interval.rs`, `shape/voxels/voxels_consts.rs`): conditions inside a
//! closure whose parameters have no type annotation. Capturing such a parameter dispatches on a
//! type the compiler does not know yet, so it picked one (`serde_json::Value`, `&_`) and the
//! crate no longer built.

pub fn masks() -> Vec<(u32, usize)> {
    let mut out = Vec::new();
    let mut set_mask = |mask, octant| {
        if octant < 4 {
            out.push((mask, octant));
        }
        for i in octant..octant + 1 {
            if i > 2 {
                out.push((mask, i));
            }
        }
    };
    set_mask(1, 2usize);
    set_mask(3, 5);
    out
}

pub fn search(limit: usize) -> usize {
    let push = |recursion, found: &mut Vec<usize>| {
        if recursion < limit {
            found.push(recursion + 1);
        }
    };
    let mut found = Vec::new();
    push(0, &mut found);
    found.len()
}
