// Generic numeric code, methods, trait impls and closures: robustness must keep the scalar
// type (checked with dual numbers elsewhere); here the f64 behaviour is compared.

use nalgebra::RealField;

/// A ball on a line with walls at 0 and `width`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball<S> {
    /// Position.
    pub x: S,
    /// Velocity.
    pub v: S,
}

/// Something that can be stepped.
pub trait Step<S> {
    /// Advances by `dt`, logging its branches.
    fn step(&mut self, dt: S, width: S, log: &mut Vec<bool>);
}

impl<S: RealField + Copy> Step<S> for Ball<S> {
    fn step(&mut self, dt: S, width: S, log: &mut Vec<bool>) {
        self.x += self.v * dt;
        if self.x < S::zero() {
            log.push(true);
            self.x = -self.x;
            self.v = -self.v;
        } else {
            log.push(false);
            if self.x > width {
                log.push(true);
                self.x = width + width - self.x;
                self.v = -self.v;
            } else {
                log.push(false);
            }
        }
    }
}

/// Simulates `steps` steps with per-step thrust, and returns the final ball.
pub fn simulate<S: RealField + Copy>(thrust: &[S], width: S, log: &mut Vec<bool>) -> Ball<S> {
    let mut ball = Ball { x: width / (S::one() + S::one()), v: S::zero() };
    let clip = |a: S, log: &mut Vec<bool>| -> S {
        if a > S::one() {
            log.push(true);
            return S::one();
        }
        log.push(false);
        let low = a < -S::one();
        log.push(low);
        if a < -S::one() { -S::one() } else { a }
    };
    for t in 0..thrust.len() {
        ball.v += clip(thrust[t], log);
        ball.step(S::one(), width, log);
    }
    ball
}
