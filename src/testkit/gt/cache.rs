//! The disk cache of rendered ground truth.
//!
//! One file per (scene, width, height, spp, [`CACHE_VERSION`]) under `$AMD_AO_GT_CACHE`, or
//! `<crate>/target/groundtruth-cache/` when unset, named `<scene>_<W>x<H>_<spp>spp_v<V>.bin`.
//! Layout, all little-endian: the 8 magic bytes `AMDAOGT\0`, u32 version, u32 name length, the
//! name's bytes, u32 width, height, spp, f32 radius, fov, aspect, near, far, u64 FNV-1a of the
//! payload; then the payload as f32: depth (n), normals (4n), positions (3n), AO (n),
//! obscurance (n), n = width·height. A file that is short, long, of another key or whose
//! checksum fails is ignored and rewritten.

use super::scenes::GtKind;
use super::GroundTruth;
use crate::hdao::Camera;
use std::path::{Path, PathBuf};

/// Bump when geometry, cameras, radii, the estimator or the file layout change.
pub const CACHE_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"AMDAOGT\0";

pub fn cache_dir() -> PathBuf {
    match std::env::var_os("AMD_AO_GT_CACHE") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target")
            .join("groundtruth-cache"),
    }
}

pub fn file_name(kind: GtKind, width: u32, height: u32, spp: u32) -> String {
    format!("{}_{}x{}_{}spp_v{}.bin", kind.name(), width, height, spp, CACHE_VERSION)
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn payload(gt: &GroundTruth) -> Vec<u8> {
    let n = gt.depth.len();
    let mut p = Vec::with_capacity(n * 10 * 4);
    let mut put = |v: f32| p.extend_from_slice(&v.to_le_bytes());
    gt.depth.iter().for_each(|&v| put(v));
    gt.normals.iter().flatten().for_each(|&v| put(v));
    gt.positions.iter().flatten().for_each(|&v| put(v));
    gt.ao.iter().for_each(|&v| put(v));
    gt.obscurance.iter().for_each(|&v| put(v));
    p
}

/// The file's bytes for `gt`.
pub fn encode(gt: &GroundTruth) -> Vec<u8> {
    let body = payload(gt);
    let name = gt.kind.name().as_bytes();
    let mut b = Vec::with_capacity(body.len() + 64);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&CACHE_VERSION.to_le_bytes());
    b.extend_from_slice(&(name.len() as u32).to_le_bytes());
    b.extend_from_slice(name);
    for v in [gt.width, gt.height, gt.spp] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in [
        gt.radius,
        gt.camera.fov,
        gt.camera.aspect,
        gt.camera.near,
        gt.camera.far,
    ] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&fnv1a(&body).to_le_bytes());
    b.extend_from_slice(&body);
    b
}

struct Reader<'a>(&'a [u8]);
impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        if self.0.len() < n {
            return None;
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Some(a)
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn f32(&mut self) -> Option<f32> {
        Some(f32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// Parses a file for the key (kind, width, height, spp); None if it is not exactly that.
pub fn decode(bytes: &[u8], kind: GtKind, width: u32, height: u32, spp: u32) -> Option<GroundTruth> {
    let mut r = Reader(bytes);
    if r.take(8)? != MAGIC || r.u32()? != CACHE_VERSION {
        return None;
    }
    let len = r.u32()? as usize;
    if r.take(len)? != kind.name().as_bytes() {
        return None;
    }
    if (r.u32()?, r.u32()?, r.u32()?) != (width, height, spp) {
        return None;
    }
    let radius = r.f32()?;
    let camera = Camera {
        fov: r.f32()?,
        aspect: r.f32()?,
        near: r.f32()?,
        far: r.f32()?,
    };
    let sum = r.u64()?;
    let n = width as usize * height as usize;
    if r.0.len() != n * 10 * 4 || fnv1a(r.0) != sum {
        return None;
    }
    let mut f = r.0.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
    let mut take = |k: usize| (&mut f).take(k).collect::<Vec<f32>>();
    let depth = take(n);
    let normals = take(4 * n).chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    let positions = take(3 * n).chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let ao = take(n);
    let obscurance = take(n);
    Some(GroundTruth {
        kind,
        width,
        height,
        spp,
        radius,
        camera,
        depth,
        normals,
        positions,
        ao,
        obscurance,
    })
}

/// Reads the cached file for the key from `dir`, if present and valid.
pub fn load(dir: &Path, kind: GtKind, width: u32, height: u32, spp: u32) -> Option<GroundTruth> {
    let bytes = std::fs::read(dir.join(file_name(kind, width, height, spp))).ok()?;
    decode(&bytes, kind, width, height, spp)
}

/// Writes `gt` into `dir` (created if missing) through a temporary file and a rename, so a
/// concurrent reader never sees half a file.
pub fn store(dir: &Path, gt: &GroundTruth) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(file_name(gt.kind, gt.width, gt.height, gt.spp));
    let tmp = dir.join(
        format!(
            "{}.tmp{}-{:?}",
            file_name(gt.kind, gt.width, gt.height, gt.spp),
            std::process::id(),
            std::thread::current().id()
        )
        .replace(['(', ')'], ""),
    );
    std::fs::write(&tmp, encode(gt))?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

/// Where the result came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Cache,
    Traced,
}

/// The ground truth for the key from `dir`, tracing (and storing) it when the file is missing
/// or invalid. A failed store is reported on stderr, not an error.
pub fn load_or_render_in(dir: &Path, kind: GtKind, width: u32, height: u32, spp: u32) -> (GroundTruth, Source) {
    if let Some(gt) = load(dir, kind, width, height, spp) {
        return (gt, Source::Cache);
    }
    let gt = super::render(kind, width, height, spp);
    if let Err(e) = store(dir, &gt) {
        eprintln!("ground truth: cannot write the cache in {}: {e}", dir.display());
    }
    (gt, Source::Traced)
}
