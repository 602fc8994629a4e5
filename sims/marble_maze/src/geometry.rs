//! Axis-aligned boxes and the signed distance from the marble (a disc) to them.
//!
//! The distance functions are generic over the scalar so that they can be differentiated with a
//! forward-mode dual number. They avoid functions whose derivative is undefined where the marble
//! actually goes: the Euclidean (square-root) distance is only used in a box's corner region,
//! where it is strictly positive, and face distances are plain differences.

use nalgebra::{RealField, Vector2};

/// An axis-aligned box obstacle (a wall segment of the maze).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    /// Centre of the box.
    pub center: [f64; 2],
    /// Half of the box's width and height.
    pub half_extents: [f64; 2],
}

impl Obstacle {
    /// The box spanning `min` to `max` (componentwise `min <= max`).
    pub fn from_corners(min: [f64; 2], max: [f64; 2]) -> Self {
        Self {
            center: [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])],
            half_extents: [0.5 * (max[0] - min[0]), 0.5 * (max[1] - min[1])],
        }
    }

    /// Lower-left corner.
    pub fn min(&self) -> [f64; 2] {
        [
            self.center[0] - self.half_extents[0],
            self.center[1] - self.half_extents[1],
        ]
    }

    /// Upper-right corner.
    pub fn max(&self) -> [f64; 2] {
        [
            self.center[0] + self.half_extents[0],
            self.center[1] + self.half_extents[1],
        ]
    }

    /// The same box grown by `margin` on every side.
    pub fn inflated(&self, margin: f64) -> Self {
        Self {
            center: self.center,
            half_extents: [self.half_extents[0] + margin, self.half_extents[1] + margin],
        }
    }

    /// Whether the closed box contains the point.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (p[0] - self.center[0]).abs() <= self.half_extents[0]
            && (p[1] - self.center[1]).abs() <= self.half_extents[1]
    }

    /// Whether the closed segment from `a` to `b` touches the closed box (slab method).
    pub fn intersects_segment(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (lo, hi) = (self.min(), self.max());
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for k in 0..2 {
            let d = b[k] - a[k];
            if d == 0.0 {
                if a[k] < lo[k] || a[k] > hi[k] {
                    return false;
                }
            } else {
                let ta = (lo[k] - a[k]) / d;
                let tb = (hi[k] - a[k]) / d;
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// Signed distance from the surface of a disc (centre `pos`, radius `radius`) to the box:
/// positive when apart, negative when the disc penetrates the box.
///
/// Outside the box in both axes this is the Euclidean distance to the nearest corner (strictly
/// positive there, so its square root is differentiable); otherwise it is the largest per-axis
/// distance to a face.
pub fn disc_box_distance<S: RealField + Copy>(obs: &Obstacle, pos: &Vector2<S>, radius: f64) -> S {
    let qx = (pos.x - S::from_subset(&obs.center[0])).abs() - S::from_subset(&obs.half_extents[0]);
    let qy = (pos.y - S::from_subset(&obs.center[1])).abs() - S::from_subset(&obs.half_extents[1]);
    let r = S::from_subset(&radius);
    if qx > S::zero() && qy > S::zero() {
        (qx * qx + qy * qy).sqrt() - r
    } else {
        qx.max(qy) - r
    }
}

/// Signed distance (as [`disc_box_distance`]) together with the unit normal pointing from the
/// box towards the disc centre, along which the disc must move to leave the box.
pub fn disc_box_contact<S: RealField + Copy>(
    obs: &Obstacle,
    pos: &Vector2<S>,
    radius: f64,
) -> (S, Vector2<S>) {
    let dx = pos.x - S::from_subset(&obs.center[0]);
    let dy = pos.y - S::from_subset(&obs.center[1]);
    let sx = if dx < S::zero() { -S::one() } else { S::one() };
    let sy = if dy < S::zero() { -S::one() } else { S::one() };
    let qx = dx * sx - S::from_subset(&obs.half_extents[0]);
    let qy = dy * sy - S::from_subset(&obs.half_extents[1]);
    let r = S::from_subset(&radius);
    if qx > S::zero() && qy > S::zero() {
        let d = (qx * qx + qy * qy).sqrt();
        (d - r, Vector2::new(sx * qx / d, sy * qy / d))
    } else if qx > qy {
        (qx - r, Vector2::new(sx, S::zero()))
    } else {
        (qy - r, Vector2::new(S::zero(), sy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Obstacle {
        Obstacle::from_corners([-1.0, -0.5], [1.0, 0.5])
    }

    #[test]
    fn face_corner_and_inside_distances() {
        let b = unit_box();
        let (d, n) = disc_box_contact(&b, &Vector2::new(0.0_f64, 1.5), 0.25);
        assert!((d - 0.75).abs() < 1e-12 && n == Vector2::new(0.0, 1.0));
        let (d, n) = disc_box_contact(&b, &Vector2::new(-4.0_f64, 0.2), 0.25);
        assert!((d - 2.75).abs() < 1e-12 && n == Vector2::new(-1.0, 0.0));
        let (d, n) = disc_box_contact(&b, &Vector2::new(4.0_f64, 4.5), 0.0);
        assert!((d - 5.0).abs() < 1e-12 && (n - Vector2::new(0.6, 0.8)).norm() < 1e-12);
        let (d, n) = disc_box_contact(&b, &Vector2::new(0.9_f64, 0.1), 0.25);
        assert!((d + 0.35).abs() < 1e-12 && n == Vector2::new(1.0, 0.0));
    }

    #[test]
    fn distance_only_agrees_with_contact() {
        let b = Obstacle::from_corners([0.3, -0.2], [0.5, 2.0]);
        for i in -30..30 {
            for j in -30..30 {
                let p = Vector2::new(0.1 * f64::from(i), 0.1 * f64::from(j));
                let d = disc_box_distance(&b, &p, 0.2);
                assert!((d - disc_box_contact(&b, &p, 0.2).0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn segment_box_intersection() {
        let b = unit_box();
        assert!(b.intersects_segment([-2.0, 0.0], [2.0, 0.0]));
        assert!(b.intersects_segment([0.0, -2.0], [0.0, 2.0]));
        assert!(b.intersects_segment([-2.0, -2.0], [2.0, 2.0]));
        assert!(!b.intersects_segment([-2.0, 1.0], [2.0, 1.0]));
        assert!(!b.intersects_segment([1.5, -2.0], [3.0, 2.0]));
        assert!(!b.intersects_segment([-3.0, 0.0], [-1.5, 0.0]));
        assert!(b.contains([1.0, 0.5]) && !b.contains([1.01, 0.0]));
    }
}
