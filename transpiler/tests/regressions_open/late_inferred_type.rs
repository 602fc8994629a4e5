//! OPEN (found on rapier2d 0.36, `soft_contact_assembly_body_contacts.rs`): a variable whose
//! type is only inferred from the condition that reads it (`let particle = None;` ...
//! `if takes_u32(p)`). The capture `site![p]` comes before the condition, so rustc resolves
//! the capture's autoref-specialised method while `p`'s type is still unknown and commits to
//! the wrong impl (`CaptureRealRef`, as if `p` were a reference), then fails with E0277 once
//! the condition fixes `p: u32`. Not fixed yet; `tests/compiles.rs` keeps it as an ignored test.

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
