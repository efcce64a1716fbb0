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
        Self::new(code, format!("{what} failed with {}", result_name(result)))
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

/// A Vulkan enum value by its name in the spec without the type prefix (`R8G8_UNORM`,
/// `SHADER_READ_ONLY_OPTIMAL`), or "the unknown value N" for one that has none: the words
/// messages use instead of Rust debug text.
pub fn vk_name(value: impl fmt::Debug) -> String {
    let s = format!("{value:?}");
    if s.chars().next().is_some_and(|c| c.is_ascii_uppercase()) && s.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_') {
        s
    } else {
        let n: String = s.chars().filter(|c| c.is_ascii_digit() || *c == '-').collect();
        format!("the unknown value {n}")
    }
}

/// Several Vulkan names, "A, B or C".
pub fn vk_names<T: fmt::Debug + Copy>(values: &[T]) -> String {
    let names: Vec<String> = values.iter().map(|&v| vk_name(v)).collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.clone(),
        None => String::new(),
    }
}

/// A failed call's result as the spec names it (`VK_ERROR_DEVICE_LOST`).
pub fn result_name(r: vk::Result) -> String {
    let n = vk_name(r);
    if n.starts_with("the unknown") {
        format!("the unknown result {}", r.as_raw())
    } else {
        format!("VK_{n}")
    }
}

/// Memory property flags in words ("device-local", "host-visible and host-coherent").
pub fn memory_words(want: vk::MemoryPropertyFlags) -> String {
    let names = [
        (vk::MemoryPropertyFlags::DEVICE_LOCAL, "device-local"),
        (vk::MemoryPropertyFlags::HOST_VISIBLE, "host-visible"),
        (vk::MemoryPropertyFlags::HOST_COHERENT, "host-coherent"),
        (vk::MemoryPropertyFlags::HOST_CACHED, "host-cached"),
    ];
    let v: Vec<&str> = names.iter().filter(|(f, _)| want.contains(*f)).map(|(_, n)| *n).collect();
    if v.is_empty() { "of any kind".into() } else { v.join(" and ") }
}

/// Format features in words ("colour attachment and blending").
pub fn format_feature_words(f: vk::FormatFeatureFlags) -> String {
    let names = [
        (vk::FormatFeatureFlags::COLOR_ATTACHMENT, "colour-attachment"),
        (vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND, "blending"),
        (vk::FormatFeatureFlags::STORAGE_IMAGE, "storage-image"),
        (vk::FormatFeatureFlags::SAMPLED_IMAGE, "sampled-image"),
        (vk::FormatFeatureFlags::UNIFORM_TEXEL_BUFFER, "uniform-texel-buffer"),
    ];
    let v: Vec<&str> = names.iter().filter(|(n, _)| f.contains(*n)).map(|(_, w)| *w).collect();
    format!("{} support", v.join(" and "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vulkan_values_read_as_their_spec_names() {
        assert_eq!(vk_name(vk::Format::R8G8_UNORM), "R8G8_UNORM");
        assert_eq!(vk_name(vk::ImageLayout::from_raw(0x7fff_ffff)), "the unknown value 2147483647");
        assert_eq!(vk_names(&[vk::ImageLayout::GENERAL, vk::ImageLayout::READ_ONLY_OPTIMAL, vk::ImageLayout::UNDEFINED]),
            "GENERAL, READ_ONLY_OPTIMAL or UNDEFINED");
        assert_eq!(result_name(vk::Result::ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
        assert_eq!(memory_words(vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT), "host-visible and host-coherent");
    }
}
