//! The map from raw parameters to a platform segment in world coordinates.

use crate::task::Task;

/// Maps four raw numbers `[x1, y1, x2, y2]` to a platform segment `[x1, y1, x2, y2]` in world
/// coordinates, so that any input is a valid platform.
///
/// The raw numbers are world coordinates (metres). The transform is:
/// 1. a NaN coordinate becomes the centre of the scene on its axis;
/// 2. each coordinate is clamped into `task.bounds` (so `±inf` goes to the edge);
/// 3. a segment longer than `task.max_platform_length` is shrunk about its midpoint to that
///    length (the midpoint is inside the bounds, which are convex, so the result stays inside).
///
/// The map is continuous on finite inputs and the identity on segments that are inside the
/// bounds and short enough.
///
/// # Panics
///
/// If `raw` has fewer than four numbers; only the first four are read.
pub fn platform_from_theta(task: &Task, raw: &[f64]) -> [f64; 4] {
    let bounds = task.bounds;
    let center = bounds.center();
    let x1 = clamp_or_default(raw[0], bounds.x_min, bounds.x_max, center[0]);
    let y1 = clamp_or_default(raw[1], bounds.y_min, bounds.y_max, center[1]);
    let x2 = clamp_or_default(raw[2], bounds.x_min, bounds.x_max, center[0]);
    let y2 = clamp_or_default(raw[3], bounds.y_min, bounds.y_max, center[1]);
    let length = (x2 - x1).hypot(y2 - y1);
    if length > task.max_platform_length {
        let scale = task.max_platform_length / length;
        let mx = 0.5 * (x1 + x2);
        let my = 0.5 * (y1 + y2);
        let hx = 0.5 * (x2 - x1) * scale;
        let hy = 0.5 * (y2 - y1) * scale;
        return [mx - hx, my - hy, mx + hx, my + hy];
    }
    [x1, y1, x2, y2]
}

/// `value` clamped into `[lo, hi]`, or `default` when `value` is NaN.
fn clamp_or_default(value: f64, lo: f64, hi: f64, default: f64) -> f64 {
    if value.is_nan() {
        return default;
    }
    value.clamp(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::task;

    #[test]
    fn inside_and_short_is_identity() {
        let t = task(1);
        let raw = [1.0, 2.0, 2.5, 3.0];
        assert_eq!(platform_from_theta(&t, &raw), raw);
    }

    #[test]
    fn clamps_and_replaces_nan() {
        let t = task(1);
        let p = platform_from_theta(&t, &[f64::NAN, f64::NEG_INFINITY, 5.0, 0.5]);
        assert_eq!(p, [6.0, 0.0, 5.0, 0.5]);
    }

    #[test]
    fn long_segments_shrink_about_their_midpoint() {
        let t = task(1);
        let p = platform_from_theta(&t, &[0.0, 5.0, 10.0, 5.0]);
        let length = (p[2] - p[0]).hypot(p[3] - p[1]);
        assert!((length - t.max_platform_length).abs() < 1e-12);
        assert!((0.5 * (p[0] + p[2]) - 5.0).abs() < 1e-12);
    }
}
