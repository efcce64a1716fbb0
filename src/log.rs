//! Where the library's lines go: stderr, or the engine's callback (`AO_SetLogCallback`).
//! Verbose lines (`m_EnableVerboseLogging`: one line per decision and per refused call) and the
//! validation messages of the embedded device both come here, one call per line, without the
//! trailing newline.

use crate::ffi::desc::AO_LOG_CALLBACK;
use std::ffi::{c_char, c_void, CString};
use std::io::Write;
use std::sync::Mutex;

#[derive(Clone, Copy)]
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
///
/// The sink is copied out and the lock released before the callback runs, so the callback may
/// call `AO_SetLogCallback` itself (or log through another library call) without deadlocking.
/// A line already on its way on another thread may thus still reach the callback that was set
/// when it started.
pub fn emit(line: &str) {
    let text = format!("amd_ao: {line}");
    let sink = *SINK.lock().unwrap_or_else(|e| e.into_inner());
    match sink {
        Some(s) => {
            // An interior NUL cannot come from our messages, but a driver string could hold one.
            let c = CString::new(text.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the engine's function, with a valid C string alive for the call.
            unsafe { (s.callback)(c.as_ptr(), s.user as *mut c_void) };
        }
        // Straight to fd 2, not `eprintln!`: that panics when stderr is closed (a panic in the
        // validation callback would abort the host), and test harnesses capture it.
        None => {
            let _ = writeln!(std::io::stderr().lock(), "{text}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;
    use std::time::Duration;

    static LINES: Mutex<Vec<String>> = Mutex::new(Vec::new());

    unsafe extern "C" fn collect(line: *const c_char, _user: *mut c_void) {
        // SAFETY: `emit` passes a NUL-terminated line alive for the call.
        let line = unsafe { std::ffi::CStr::from_ptr(line) }.to_string_lossy().into_owned();
        LINES.lock().unwrap_or_else(|e| e.into_inner()).push(line);
    }

    /// Swaps itself for `collect`, as an engine that re-routes its log from inside it would.
    unsafe extern "C" fn replace_self(line: *const c_char, user: *mut c_void) {
        set_callback(Some(collect), user);
        // SAFETY: forwarding the same line, still alive.
        unsafe { collect(line, user) };
    }

    #[test]
    fn a_callback_may_set_the_callback() {
        let (done, finished) = mpsc::channel();
        // On its own thread so that a deadlock fails the test instead of hanging it.
        std::thread::spawn(move || {
            set_callback(Some(replace_self), std::ptr::null_mut());
            emit("first");
            emit("second");
            set_callback(None, std::ptr::null_mut());
            let _ = done.send(());
        });
        assert!(
            finished.recv_timeout(Duration::from_secs(10)).is_ok(),
            "emit deadlocked: the callback's AO_SetLogCallback waited for the lock emit held"
        );
        // Other unit tests may log meanwhile (the sink is process-wide): keep this test's lines.
        let lines: Vec<String> =
            LINES.lock().unwrap_or_else(|e| e.into_inner()).iter().filter(|l| l.ends_with("first") || l.ends_with("second")).cloned().collect();
        assert_eq!(lines, ["amd_ao: first", "amd_ao: second"]);
    }
}
