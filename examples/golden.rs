//! Bit-identity check: renders a fixed matrix of configurations (every AO path: fused, direct
//! de-interleaved, pre-processed scaled layers, random taps, normals, blur, combine, upsample,
//! working precision, depth conventions, projections) through the C entry points on the
//! embedded device, and prints one FNV-1a hash of the output bits per configuration.
//!
//! Run it on two builds and diff the lines: a refactor that keeps every output bit identical
//! prints the same file. `cargo run --release --features testkit --example golden > a.txt`

use amd_ao::ffi::api::*;
use amd_ao::ffi::desc::*;
use amd_ao::testkit::runner::{HostRunner, RunConfig};
use amd_ao::testkit::scenes::{render, SceneKind};

fn fnv(data: &[f32]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for v in data {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    valleys: usize,
    normals: Option<amd_ao::hdao::NormalDecode>,
    /// Per layer: (process, scale, blur, taps).
    layers: [(i32, f32, i32, u32); 3],
    fp32: u32,
    reversed: bool,
    ortho: bool,
    bilateral: u32,
}

const OFF: (i32, f32, i32, u32) = (-1, 1.0, -1, 0);

fn cases() -> Vec<Case> {
    use amd_ao::hdao::NormalDecode as N;
    let base = Case { name: "", valleys: 16, normals: None, layers: [(0, 1.0, -1, 0), OFF, OFF], fp32: 0, reversed: false, ortho: false, bilateral: 0 };
    let mut v = Vec::new();
    for valleys in [8, 16, 24, 32] {
        for taps in [0u32, 1, 2] {
            for factor in [0i32, 1, 2, 3] {
                for normals in [None, Some(N::Signed)] {
                    for fp32 in [0u32, 1] {
                        v.push(Case { name: "single", valleys, normals, layers: [(factor, 1.0, -1, taps), OFF, OFF], fp32, ..base });
                    }
                }
            }
        }
    }
    for normals in [None, Some(N::Amd), Some(N::Unorm), Some(N::Signed)] {
        for fp32 in [0u32, 1] {
            for bilateral in [0u32, 1] {
                // AMD v1.0's three layers, and v2.0's de-interleaved ones, with blurs.
                v.push(Case { name: "v1", normals, fp32, bilateral, layers: [(0, 1.0, 1, 0), (0, 0.5, 1, 0), (0, 0.25, 1, 0)], ..base });
                v.push(Case { name: "v2", normals, fp32, bilateral, layers: [(1, 1.0, 0, 1), (2, 0.5, 2, 0), (3, 0.25, 3, 2)], ..base });
                v.push(Case { name: "scaled", normals, fp32, bilateral, layers: [OFF, (2, 0.5, -1, 0), OFF], ..base });
            }
        }
    }
    for reversed in [false, true] {
        for ortho in [false, true] {
            for fp32 in [0u32, 1] {
                v.push(Case { name: "depth", reversed, ortho, fp32, layers: [(0, 1.0, 1, 0), (1, 0.5, -1, 0), OFF], normals: Some(N::Signed), ..base });
                v.push(Case { name: "depth1", reversed, ortho, fp32, ..base });
            }
        }
    }
    v
}

fn main() {
    let mut r = HostRunner::new(false).expect("AO_Initialize");
    let (w, h) = (160, 96);
    let scenes: Vec<_> = [SceneKind::Room, SceneKind::Stairs].iter().map(|k| render(*k, w, h)).collect();
    for (ci, c) in cases().iter().enumerate() {
        let mut cfg = RunConfig::new(c.valleys, c.normals);
        cfg.params = amd_ao::testkit::default_params(c.valleys);
        for scene in &scenes {
            r.configure(scene, &cfg);
            let d = &mut r.desc;
            for (i, (process, scale, blur, taps)) in c.layers.iter().enumerate() {
                d.m_LayerProcess[i] = *process;
                d.m_MultiResLayerScale[i] = *scale;
                d.m_BilateralBlurRadius[i] = *blur;
                d.m_TapType[i] = *taps;
                d.m_SampleCount[i] = d.m_SampleCount[0];
            }
            d.m_WorkingPrecision = c.fp32;
            d.m_UpsampleMode = c.bilateral;
            d.m_DepthConvention = c.reversed as u32;
            d.m_Projection = c.ortho as u32;
            let mut depth = scene.depth.clone();
            if c.reversed {
                // Same geometry, reversed convention: 1 - z keeps sky (1.0) at 0.
                depth.iter_mut().for_each(|z| *z = 1.0 - *z);
            }
            let code = AO_Resize(d);
            if code != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
                println!("{ci:3} {} {:?}: resize {}", c.name, scene.kind, code_name(code));
                continue;
            }
            let n = (w * h) as usize;
            let mut out = vec![f32::NAN; n];
            let normals = c.normals.map(|dec| HostRunner::normals_for(scene, dec));
            let nptr = normals.as_ref().map(|v| v.as_ptr() as *const f32).unwrap_or(std::ptr::null());
            let code = AO_RenderHostMemory(&r.desc, depth.as_ptr(), nptr, out.as_mut_ptr());
            if code != AO_RETURN_CODE::AO_RETURN_CODE_SUCCESS {
                println!("{ci:3} {} {:?}: render {}", c.name, scene.kind, code_name(code));
                continue;
            }
            let mean = out.iter().map(|v| *v as f64).sum::<f64>() / n as f64;
            println!("{ci:3} {:8} {:?} {:016x} mean {mean:.6}", c.name, scene.kind, fnv(&out));
        }
    }
}
