//! The robot's physics, pinned bit for bit.
//!
//! The workspace builds rapier3d from `vendor/rapier3d`, patched to build the multibody mass
//! matrix on the columns that can be nonzero (`vendor/rapier3d/PATCHES.md`). The patch claims
//! the same results, bit for bit, as rapier3d 0.36.1 from crates.io. These tests hold it to
//! that: the fingerprints below were recorded with the unpatched crate (the `[patch]` entry
//! removed from the workspace's `Cargo.toml`), over every step's torso position and height of
//! whole episodes, a walk that reaches the target and a jittery one that falls about. A change
//! of rapier3d, of its patch or of the simulator that moves a single bit fails here; every
//! result file under `results/` was made with the physics these fingerprints pin.
#[allow(unused_extern_crates)]
extern crate password_locomotion_traced as password_locomotion; // added by pylic-transpiler: the copy's library is renamed

use password_locomotion::{Outcome, simulate, task};

/// FNV-1a over the bits of every step's torso position and height.
fn fingerprint(outcome: &Outcome) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let mut feed = |x: f64| {
        for byte in x.to_bits().to_le_bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for (p, h) in outcome.path.iter().zip(&outcome.height) {
        feed(p[0]);
        feed(p[1]);
        feed(*h);
    }
    hash
}

/// The README's scripted walk for task 13 (password 1-2-0): presses 1, 2, 0, then into the target.
fn scripted_walk() -> Vec<f64> {
    let mut theta = Vec::new();
    for (segments, uv) in [
        (3, [0.08, 1.0]),
        (3, [-0.99, -0.24]),
        (3, [-0.14, -1.0]),
        (6, [-0.69, 1.0]),
        (9, [0.0, 0.0]),
    ] {
        for _ in 0..segments {
            theta.extend_from_slice(&uv);
        }
    }
    theta
}

/// A theta that changes direction every segment, in [-1, 1] (a fixed linear congruential
/// sequence): contacts, slips and falls a smooth walk does not have.
fn jittery_walk(len: usize) -> Vec<f64> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..len)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

#[test]
fn the_scripted_walk_is_bit_for_bit_the_unpatched_physics() {
    let task = task(13);
    let outcome = simulate(&task, &scripted_walk());
    assert_eq!(outcome.press_order(), vec![1, 2, 0]);
    assert_eq!(outcome.opened_at, Some(456));
    assert_eq!(outcome.reached_at, Some(731));
    assert_eq!(
        fingerprint(&outcome),
        SCRIPTED_FINGERPRINT,
        "{:#018x}",
        fingerprint(&outcome)
    );
}

#[test]
fn a_jittery_walk_is_bit_for_bit_the_unpatched_physics() {
    let task = task(15);
    let outcome = simulate(&task, &jittery_walk(task.theta_len()));
    assert_eq!(
        fingerprint(&outcome),
        JITTERY_FINGERPRINT,
        "{:#018x}",
        fingerprint(&outcome)
    );
}

/// Recorded with rapier3d 0.36.1 from crates.io, unpatched.
const SCRIPTED_FINGERPRINT: u64 = 0xffda_cc04_b62c_3ed9;
/// Recorded with rapier3d 0.36.1 from crates.io, unpatched.
const JITTERY_FINGERPRINT: u64 = 0x409f_0a40_2384_49ee;
