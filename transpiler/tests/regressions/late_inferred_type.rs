//! Found on rapier2d 0.36 (`soft_contact_assembly_body_contacts.rs`): a variable whose type is
//! only inferred from the condition that reads it (`let particle = None;` ... `if
//! takes_u32(p)`). When the instrumented condition put the capture `site![p]` before the
//! original condition, rustc resolved the capture's autoref-specialised method while `p`'s type
//! was still unknown, committed to the wrong impl (`CaptureRealRef`, as if `p` were a
//! reference) and failed with E0277 once the condition fixed `p: u32`. Fixed by emitting
//! `if !__pylic_tracing { c } else { record }`: the original condition is type-checked first.

pub fn late(flag: bool) -> u32 {
    let particle = None;
    let mut n = 0;
    if flag {
        n += 1;
    }
    if let Some(p) = particle {
        if takes_u32(p) {
            n += p;
        }
    }
    n
}

fn takes_u32(x: u32) -> bool {
    x > 1
}
