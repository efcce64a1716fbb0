//! Re-runs a capture written with m_EnableCapture through the C entry points, as an engine
//! would (the core never calls its own C boundary, so this lives in the test kit).

use crate::ffi::api::*;
use crate::ffi::desc::*;
use ash::vk;
use std::path::Path;

/// A capture folder read back: the desc text and the raw arrays.
pub struct Loaded {
    pub desc_text: String,
    pub width: u32,
    pub height: u32,
    pub depth: Vec<f32>,
    pub normals: Option<Vec<f32>>,
    pub ao: Vec<f32>,
}

fn read_f32(path: &Path, want: usize) -> Result<Vec<f32>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() != want * 4 {
        return Err(format!("{}: {} bytes, expected {}", path.display(), bytes.len(), want * 4));
    }
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

/// Reads a capture folder (`desc.txt` gives the size and whether normals were captured).
pub fn load(dir: &Path) -> Result<Loaded, String> {
    let desc_text = std::fs::read_to_string(dir.join("desc.txt")).map_err(|e| format!("desc.txt: {e}"))?;
    let mut d = crate::settings::default_desc();
    crate::ffi::serialize::apply_text(&mut d, &desc_text)?;
    let (w, h) = (d.m_SrvSize.x, d.m_SrvSize.y);
    let n = w as usize * h as usize;
    let normals = if d.m_NormalOption != 0 { Some(read_f32(&dir.join("normals.f32"), n * 4)?) } else { None };
    Ok(Loaded {
        depth: read_f32(&dir.join("depth.f32"), n)?,
        ao: read_f32(&dir.join("ao.f32"), n)?,
        normals,
        desc_text,
        width: w,
        height: h,
    })
}


/// What [`replay`] found.
#[derive(Clone, Copy, Debug)]
pub struct Replay {
    pub width: u32,
    pub height: u32,
    pub max_abs: f32,
    /// Pixels that differ by more than 1/255.
    pub over_one_step: usize,
}

/// Re-runs a capture through the host-memory path on a fresh embedded context with the
/// captured desc's value fields, and compares the AO with the captured output.
pub fn replay(dir: &Path) -> Result<Replay, String> {
    let c = load(dir)?;
    let mut d = crate::settings::default_desc();
    crate::ffi::serialize::apply_text(&mut d, &c.desc_text)?;
    d.m_EnableCapture = false;
    d.m_RtvOutputFormat = vk::Format::UNDEFINED; // host memory only
    d.m_QueueFamilyIndex = 0;
    let code = |r: AO_RETURN_CODE, what: &str| {
        if r == AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS { Ok(()) } else { Err(format!("{what}: {r:?}")) }
    };
    code(AO_Initialize(&mut d), "AO_Initialize")?;
    let mut out = vec![0.0f32; c.ao.len()];
    let nptr = c.normals.as_ref().map(|n| n.as_ptr()).unwrap_or(std::ptr::null());
    let r = code(AO_Resize(&d), "AO_Resize")
        .and_then(|_| code(AO_RenderHostMemory(&d, c.depth.as_ptr(), nptr, out.as_mut_ptr()), "AO_RenderHostMemory"));
    let _ = AO_Release(&mut d);
    r?;
    let mut max_abs = 0.0f32;
    let mut over = 0;
    for (a, b) in out.iter().zip(&c.ao) {
        let e = (a - b).abs();
        if !(e <= 1.0 / 255.0) {
            over += 1;
        }
        if !(e <= max_abs) {
            max_abs = if e.is_nan() { f32::INFINITY } else { e };
        }
    }
    Ok(Replay { width: c.width, height: c.height, max_abs, over_one_step: over })
}
