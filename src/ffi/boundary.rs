//! The one panic boundary and the pointer helpers every entry point uses.

use crate::context::Context;
use crate::error::{AoError, AoResult};
use crate::ffi::desc::{AO_DESC, AO_RETURN_CODE};
use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// The addresses of the contexts AO_Initialize made and AO_Release has not yet freed. A desc's
/// m_pOpaque is looked up here before it is dereferenced, so a released desc, a copy of one,
/// or uninitialised memory gets NOT_INITIALIZED instead of undefined behaviour. The lock is
/// held only for the lookup, insert or remove, never while a context runs, so contexts on
/// different threads stay independent. What it cannot catch: a context released on one thread
/// while another uses it (the caller's bug, as the threading rule says), and a stale copy whose
/// address a newer context happens to reuse.
static LIVE: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

fn live() -> std::sync::MutexGuard<'static, BTreeSet<usize>> {
    // A panic while the lock is held cannot leave the set half-changed (single inserts and
    // removes), so a poisoned lock is still usable.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Whether `p` is a context AO_Initialize made and AO_Release has not freed.
pub(crate) fn is_live(p: *const std::ffi::c_void) -> bool {
    !p.is_null() && live().contains(&(p as usize))
}

/// Records a context AO_Initialize made.
pub(crate) fn register(p: *const Context) {
    live().insert(p as usize);
}

/// Forgets `p`; true when it was live (then, and only then, the caller may free it).
pub(crate) fn unregister(p: *const std::ffi::c_void) -> bool {
    !p.is_null() && live().remove(&(p as usize))
}

/// The one-line reason every entry point gives for a non-NULL m_pOpaque that is not live.
pub(crate) const NOT_LIVE: &str =
    "m_pOpaque is not a live context (released, copied from a released desc, or uninitialised memory)";

/// Runs `f`, turning an error into its code (logged with verbose logging) and a panic into
/// AO_RETURN_CODE_FAIL. No panic crosses the C boundary.
pub(crate) fn guard(name: &str, verbose: bool, f: impl FnOnce() -> AoResult<()>) -> AO_RETURN_CODE {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS,
        Ok(Err(e)) => {
            if verbose {
                crate::log::emit(&format!("{name}: {e}"));
            }
            e.code
        }
        Err(_) => {
            if verbose {
                crate::log::emit(&format!("{name}: internal panic caught"));
            }
            AO_RETURN_CODE::AO_RETURN_CODE_FAIL
        }
    }
}

/// The verbose flag of a desc pointer that may be NULL.
pub(crate) fn verbose(desc: *const AO_DESC) -> bool {
    // Read as a byte: a garbage desc (which must still get a code back) may hold any value
    // there, and a bool that is neither 0 nor 1 is undefined behaviour in Rust.
    // SAFETY: a non-NULL desc points at memory the size of an AO_DESC (the caller's contract).
    !desc.is_null() && unsafe { std::ptr::addr_of!((*desc).m_EnableVerboseLogging).cast::<u8>().read() } != 0
}

pub(crate) fn desc_ref<'a>(desc: *const AO_DESC) -> AoResult<&'a AO_DESC> {
    // SAFETY: as above.
    unsafe { desc.as_ref() }.ok_or_else(|| AoError::invalid_pointer("the desc pointer is NULL"))
}

/// The context a desc holds: the one lookup every entry point that uses a context goes
/// through. NOT_INITIALIZED for NULL and for a pointer that is not live.
pub(crate) fn context<'a>(desc: &AO_DESC) -> AoResult<&'a mut Context> {
    let p = desc.m_pOpaque as *mut Context;
    if p.is_null() {
        return Err(AoError::new(
            AO_RETURN_CODE::AO_RETURN_CODE_NOT_INITIALIZED,
            "the desc holds no context (call AO_Initialize)",
        ));
    }
    if !is_live(desc.m_pOpaque) {
        return Err(AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_NOT_INITIALIZED, NOT_LIVE));
    }
    // SAFETY: p is a live Box<Context> AO_Initialize stored (checked just above); contexts are
    // externally synchronised (one thread at a time, README), so it is not released meanwhile.
    Ok(unsafe { &mut *p })
}
