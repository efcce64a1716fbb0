//! Where the library's lines go: stderr, or the engine's callback (`AO_SetLogCallback`).
//! Verbose lines (`m_EnableVerboseLogging`: one line per decision and per refused call) and the
//! validation messages of the embedded device both come here, one call per line, without the
//! trailing newline.

use crate::ffi::desc::AO_LOG_CALLBACK;
use std::ffi::{c_char, c_void, CString};
use std::sync::Mutex;

struct Sink {
    callback: unsafe extern "C" fn(*const c_char, *mut c_void),
    user: usize,
}

static SINK: Mutex<Option<Sink>> = Mutex::new(None);

/// Sets (or with None, clears) the process-wide log callback.
pub fn set_callback(callback: AO_LOG_CALLBACK, user: *mut c_void) {
    let sink = callback.map(|callback| Sink { callback, user: user as usize });
    *SINK.lock().unwrap_or_else(|e| e.into_inner()) = sink;
}

/// Emits one line: `amd_ao: <line>` to the callback, or to stderr when none is set.
pub fn emit(line: &str) {
    let text = format!("amd_ao: {line}");
    let sink = SINK.lock().unwrap_or_else(|e| e.into_inner());
    match sink.as_ref() {
        Some(s) => {
            // An interior NUL cannot come from our messages, but a driver string could hold one.
            let c = CString::new(text.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the engine's function, with a valid C string alive for the call.
            unsafe { (s.callback)(c.as_ptr(), s.user as *mut c_void) };
        }
        None => eprintln!("{text}"),
    }
}
