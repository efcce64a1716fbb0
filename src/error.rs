//! The library's one error type, and its mapping onto `AO_RETURN_CODE`.

use crate::ffi::desc::AO_RETURN_CODE as Code;
use ash::vk;
use std::fmt;

/// An error with its return code and a one-line reason (printed with verbose logging).
#[derive(Clone, Debug, PartialEq)]
pub struct AoError {
    pub code: Code,
    pub reason: String,
}

pub type AoResult<T> = Result<T, AoError>;

/// One `AoError::name(reason)` shorthand per code that the core raises often.
macro_rules! constructors {
    ($($name:ident => $code:ident),* $(,)?) => {
        $(
            pub fn $name(reason: impl Into<String>) -> Self {
                Self::new(Code::$code, reason)
            }
        )*
    };
}

impl AoError {
    pub fn new(code: Code, reason: impl Into<String>) -> Self {
        AoError { code, reason: reason.into() }
    }
    constructors! {
        invalid_argument => AO_RETURN_CODE_INVALID_ARGUMENT,
        invalid_pointer => AO_RETURN_CODE_INVALID_POINTER,
        not_implemented => AO_RETURN_CODE_NOT_IMPLEMENTED,
        unsupported_device => AO_RETURN_CODE_UNSUPPORTED_DEVICE,
        unsupported_format => AO_RETURN_CODE_UNSUPPORTED_FORMAT,
        resize_required => AO_RETURN_CODE_RESIZE_REQUIRED,
    }
    /// A failed Vulkan call: memory and device-loss results get their own codes.
    pub fn vulkan(what: &str, result: vk::Result) -> Self {
        let code = match result {
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => Code::AO_RETURN_CODE_OUT_OF_HOST_MEMORY,
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => Code::AO_RETURN_CODE_OUT_OF_DEVICE_MEMORY,
            vk::Result::ERROR_DEVICE_LOST => Code::AO_RETURN_CODE_DEVICE_LOST,
            _ => Code::AO_RETURN_CODE_VULKAN_CALL_FAILED,
        };
        Self::new(code, format!("{what} failed: {result:?}"))
    }
}

impl fmt::Display for AoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.code.name(), self.reason)
    }
}

impl std::error::Error for AoError {}

/// `result.vk("vkCreateImage")?` turns a Vulkan result into an AoError.
pub trait VkResultExt<T> {
    fn vk(self, what: &str) -> AoResult<T>;
}

impl<T> VkResultExt<T> for Result<T, vk::Result> {
    fn vk(self, what: &str) -> AoResult<T> {
        self.map_err(|r| AoError::vulkan(what, r))
    }
}

impl Code {
    /// The code's readable name ("AO_RETURN_CODE_SUCCESS", ...), as AO_GetReturnCodeString gives it.
    pub fn name(self) -> &'static str {
        code_cstr(self as u32).to_str().unwrap_or("AO_RETURN_CODE_UNKNOWN")
    }
}

/// The name of a code's number; "AO_RETURN_CODE_UNKNOWN" for a value that is not a code (the C
/// side passes any u32).
pub fn code_cstr(code: u32) -> &'static std::ffi::CStr {
    match code {
        0 => c"AO_RETURN_CODE_SUCCESS",
        1 => c"AO_RETURN_CODE_FAIL",
        2 => c"AO_RETURN_CODE_INVALID_DEVICE",
        3 => c"AO_RETURN_CODE_INVALID_DEVICE_CONTEXT",
        4 => c"AO_RETURN_CODE_INVALID_ARGUMENT",
        5 => c"AO_RETURN_CODE_INVALID_POINTER",
        6 => c"AO_RETURN_CODE_VULKAN_CALL_FAILED",
        7 => c"AO_RETURN_CODE_NOT_INITIALIZED",
        8 => c"AO_RETURN_CODE_ALREADY_INITIALIZED",
        9 => c"AO_RETURN_CODE_UNSUPPORTED_DEVICE",
        10 => c"AO_RETURN_CODE_UNSUPPORTED_FORMAT",
        11 => c"AO_RETURN_CODE_OUT_OF_HOST_MEMORY",
        12 => c"AO_RETURN_CODE_OUT_OF_DEVICE_MEMORY",
        13 => c"AO_RETURN_CODE_DEVICE_LOST",
        14 => c"AO_RETURN_CODE_NOT_IMPLEMENTED",
        15 => c"AO_RETURN_CODE_RESIZE_REQUIRED",
        16 => c"AO_RETURN_CODE_NOT_READY",
        _ => c"AO_RETURN_CODE_UNKNOWN",
    }
}
