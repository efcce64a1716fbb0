//! The one panic boundary and the pointer helpers every entry point uses.

use crate::context::Context;
use crate::error::{AoError, AoResult};
use crate::ffi::desc::{AO_DESC, AO_RETURN_CODE};
use std::panic::{catch_unwind, AssertUnwindSafe};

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
    // SAFETY: a non-NULL desc points at a live AO_DESC (the caller's contract).
    !desc.is_null() && unsafe { (*desc).m_EnableVerboseLogging }
}

pub(crate) fn desc_ref<'a>(desc: *const AO_DESC) -> AoResult<&'a AO_DESC> {
    // SAFETY: as above.
    unsafe { desc.as_ref() }.ok_or_else(|| AoError::invalid_pointer("the desc pointer is NULL"))
}

/// The context a desc holds.
pub(crate) fn context<'a>(desc: &AO_DESC) -> AoResult<&'a mut Context> {
    let p = desc.m_pOpaque as *mut Context;
    // SAFETY: m_pOpaque is NULL or the Box<Context> AO_Initialize stored; contexts are
    // externally synchronised (one thread at a time, README).
    unsafe { p.as_mut() }.ok_or_else(|| {
        AoError::new(AO_RETURN_CODE::AO_RETURN_CODE_NOT_INITIALIZED, "the desc holds no context (call AO_Initialize)")
    })
}
