//! `?` and conditions inside `async fn`s whose futures must be `Send` (spawned on a
//! multi-threaded executor): nothing the instrumentation holds across an `.await` may make the
//! future lose `Send`.

use std::future::Future;

pub fn spawn<F: Future + Send + 'static>(f: F) -> F {
    f
}

pub async fn half(x: u32) -> Result<u32, String> {
    Ok(x / 2)
}

pub async fn quarter(x: u32) -> Result<u32, String> {
    let h = half(x).await?;
    if h > 10 {
        return Ok(half(h).await? + 0);
    }
    let q = half(h).await?;
    Ok(q)
}

pub fn spawned() {
    let _ = spawn(quarter(40));
    let _ = spawn(async {
        let x = half(3).await?;
        Ok::<u32, String>(x)
    });
}
