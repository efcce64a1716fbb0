//! Fault injection for the tests of the error paths: every Vulkan call that creates,
//! allocates or submits goes through [`guard`]. With the `testkit` feature a test can arm it to
//! fail the n-th such call with a chosen result instead of making it (so nothing leaks from the
//! injection itself); process-wide, off unless armed, and an unarmed guard costs one atomic
//! load. The shipped library (built without `testkit`) has no injection state: [`guard`] only
//! maps the call's error.

use crate::error::{AoError, AoResult};
use ash::vk;

/// Makes the call `f` (named `what` for the error); with `testkit`, fails it instead when the
/// armed countdown reaches it.
#[cfg(not(feature = "testkit"))]
#[inline(always)]
pub fn guard<T>(what: &str, f: impl FnOnce() -> Result<T, vk::Result>) -> AoResult<T> {
    f().map_err(|r| AoError::vulkan(what, r))
}

#[cfg(feature = "testkit")]
pub use armed::{arm, arm_on, calls, disarm, guard};

#[cfg(feature = "testkit")]
mod armed {
    use super::{vk, AoError, AoResult};
    use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};
    use std::sync::Mutex;

    /// Calls left before the injected failure (0: disarmed).
    static COUNTDOWN: AtomicU64 = AtomicU64::new(0);
    static RESULT: AtomicI32 = AtomicI32::new(0);
    /// Guarded calls made since the last [`arm`] (tests size their sweeps with it).
    static CALLS: AtomicU64 = AtomicU64::new(0);
    /// Only calls of this name count (None: every guarded call).
    static ONLY: Mutex<Option<&'static str>> = Mutex::new(None);

    /// Fails the `n`-th guarded call from now (n ≥ 1) with `result`, once.
    pub fn arm(n: u64, result: vk::Result) {
        arm_on(None, n, result);
    }

    /// As [`arm`], counting only the calls named `only` (e.g. "vkQueueSubmit").
    pub fn arm_on(only: Option<&'static str>, n: u64, result: vk::Result) {
        *ONLY.lock().unwrap_or_else(|e| e.into_inner()) = only;
        RESULT.store(result.as_raw(), Ordering::SeqCst);
        CALLS.store(0, Ordering::SeqCst);
        COUNTDOWN.store(n, Ordering::SeqCst);
    }

    /// Disarms; returns whether the armed failure fired.
    pub fn disarm() -> bool {
        COUNTDOWN.swap(0, Ordering::SeqCst) == 0 && RESULT.swap(0, Ordering::SeqCst) != 0
    }

    /// Guarded calls made since the last [`arm`].
    pub fn calls() -> u64 {
        CALLS.load(Ordering::SeqCst)
    }

    /// Makes the call `f` (named `what` for the error) unless the armed countdown reaches it.
    #[inline]
    pub fn guard<T>(what: &str, f: impl FnOnce() -> Result<T, vk::Result>) -> AoResult<T> {
        if COUNTDOWN.load(Ordering::Relaxed) != 0 {
            if ONLY.lock().unwrap_or_else(|e| e.into_inner()).is_some_and(|o| o != what) {
                return f().map_err(|r| AoError::vulkan(what, r));
            }
            CALLS.fetch_add(1, Ordering::SeqCst);
            if COUNTDOWN.fetch_sub(1, Ordering::SeqCst) == 1 {
                let r = vk::Result::from_raw(RESULT.load(Ordering::SeqCst));
                return Err(AoError::vulkan(what, r));
            }
        }
        f().map_err(|r| AoError::vulkan(what, r))
    }
}
