//! Found on parry2d: `#[cfg]` on instrumented statements and tails. The recording of a `cfg`'d
//! `if` must go with it (its condition reads a field only the other configuration has), and of
//! several `cfg`'d tails, whichever the configuration keeps is the body's value.

pub struct V2 {
    pub x: f64,
    pub y: f64,
}

pub struct V3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[cfg(feature = "two")]
pub type V = V2;
#[cfg(feature = "three")]
pub type V = V3;

pub fn volume(v: &V) -> f64 {
    #[cfg(feature = "two")]
    {
        v.x * v.y
    }
    #[cfg(feature = "three")]
    {
        v.x * v.y * v.z
    }
}

pub fn clamp_count(v: &V) -> usize {
    let mut n = 0;
    #[cfg(feature = "three")]
    if v.z > 0.0 {
        n += 1;
    }
    #[cfg(feature = "two")]
    if v.x > 0.0 && v.y > 0.0 {
        n += 2;
    }
    #[cfg(feature = "three")]
    if let Some(z) = Some(v.z) {
        n += z as usize;
    }
    n
}

pub fn parse(s: &str) -> Result<f64, std::num::ParseFloatError> {
    #[cfg(feature = "three")]
    s.parse::<f32>()?;
    let x: f64 = s.parse()?;
    #[allow(unused_mut)]
    {
        let mut y = x;
        Ok(y)
    }
}
