//! Primary rays (one per pixel centre) and the ray-traced AO estimator, on all cores.

use super::geom::Geometry;
use super::scenes::GtScene;
use super::GroundTruth;
use crate::hdao::{hardware_depth, Camera};
use glam::{dvec3, DVec3};

/// Largest f32 below 1, so geometry never reads as sky (as in `testkit::scenes`).
const MAX_GEOMETRY_DEPTH: f32 = 0.999_999_94;

/// Seed of every estimate (changing it changes every cached image: bump `CACHE_VERSION`).
pub const SEED: u64 = 0x6a09_e667_f3bc_c909;

/// splitmix64's finaliser: a bijective 64-bit mix.
fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// A uniform in [0, 1) from (key, counter), independent of evaluation order.
pub fn uniform(key: u64, counter: u64) -> f64 {
    let h = mix(mix(key ^ SEED).wrapping_add(counter.wrapping_mul(0x9e37_79b9_7f4a_7c15)));
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// An orthonormal basis (t, b) completing the unit normal n (Duff et al. 2017).
fn basis(n: DVec3) -> (DVec3, DVec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (
        dvec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        dvec3(b, s + n.y * n.y * a, -n.y),
    )
}

/// Offset of AO ray origins along the normal, relative to the hit's distance from the origin.
pub fn ray_offset(p: DVec3) -> f64 {
    1e-7 * (1.0 + p.length())
}

/// Ambient occlusion at `p` (on a surface with unit normal `n`, facing the open side) within
/// `radius`: `spp` = m² cosine-weighted rays in m × m jittered strata of the unit square,
/// mapped by Malley's method (r = √u₁, φ = 2π·u₂, d = (r cos φ, r sin φ, √(1 − u₁)) about n),
/// from `p + ε·n`. Returns (visibility, obscurance): visibility = unoccluded fraction,
/// obscurance = mean of min(t / radius, 1) (1 for a miss). `key` seeds the jitter.
pub fn ambient(geom: &Geometry, p: DVec3, n: DVec3, radius: f64, spp: u32, key: u64) -> (f64, f64) {
    let m = strata(spp);
    let (t1, t2) = basis(n);
    let o = p + n * ray_offset(p);
    let (mut vis, mut obs) = (0u32, 0.0f64);
    for s in 0..spp {
        let (i, j) = ((s % m) as f64, (s / m) as f64);
        let u1 = (i + uniform(key, 2 * s as u64)) / m as f64;
        let u2 = (j + uniform(key, 2 * s as u64 + 1)) / m as f64;
        let r = u1.sqrt();
        let (sp, cp) = (std::f64::consts::TAU * u2).sin_cos();
        let d = t1 * (r * cp) + t2 * (r * sp) + n * (1.0 - u1).sqrt();
        match geom.hit(o, d, radius) {
            Some(h) => obs += h.t / radius,
            None => {
                vis += 1;
                obs += 1.0;
            }
        }
    }
    (vis as f64 / spp as f64, obs / spp as f64)
}

/// √spp; panics unless spp is a perfect square ≥ 1.
pub fn strata(spp: u32) -> u32 {
    let m = (spp as f64).sqrt().round() as u32;
    assert!(
        spp >= 1 && m * m == spp,
        "samples per pixel must be a perfect square, got {spp}"
    );
    m
}

/// The unit view ray through the centre of pixel (px, py) with the exact projection (the one
/// `FovMode::Exact` inverts), computed from the f32 camera as `CameraConstants::new` does.
pub fn pixel_ray(camera: &Camera, width: u32, height: u32, px: u32, py: u32) -> DVec3 {
    let tan_v = (camera.fov as f64 * 0.5).tan();
    let tan_h = camera.aspect as f64 * tan_v;
    let ndc_x = (px as f64 + 0.5) * 2.0 / width as f64 - 1.0;
    let ndc_y = (py as f64 + 0.5) * 2.0 / height as f64 - 1.0;
    dvec3(ndc_x * tan_h, -ndc_y * tan_v, 1.0).normalize()
}

/// Worker threads: `AMD_AO_GT_THREADS` when set, else every core.
pub fn default_threads() -> usize {
    std::env::var("AMD_AO_GT_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n: &usize| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1))
}

#[derive(Clone, Copy)]
struct Px {
    depth: f32,
    normal: [f32; 4],
    pos: [f32; 3],
    ao: f32,
    obs: f32,
}

const SKY: Px = Px {
    depth: 1.0,
    normal: [0.0; 4],
    pos: [0.0; 3],
    ao: 1.0,
    obs: 1.0,
};

fn shade(scene: &GtScene, camera: &Camera, w: u32, h: u32, px: u32, py: u32, spp: u32) -> Px {
    let d = pixel_ray(camera, w, h, px, py);
    let Some(hit) = scene.geometry.hit(dvec3(0.0, 0.0, 0.0), d, f64::INFINITY) else {
        return SKY;
    };
    let p = d * hit.t;
    if p.z >= camera.far as f64 {
        return SKY;
    }
    let n = if hit.n.dot(d) > 0.0 { -hit.n } else { hit.n };
    let depth = (hardware_depth(camera, p.z) as f32).clamp(0.0, MAX_GEOMETRY_DEPTH);
    let key = py as u64 * w as u64 + px as u64;
    let (ao, obs) = if spp == 0 {
        (1.0, 1.0)
    } else {
        ambient(&scene.geometry, p, n, scene.radius, spp, key)
    };
    Px {
        depth,
        normal: [n.x as f32, n.y as f32, n.z as f32, 0.0],
        pos: p.as_vec3().to_array(),
        ao: ao as f32,
        obs: obs as f32,
    }
}

/// Renders `scene` at `width` × `height` with `spp` AO rays per pixel (0: geometry only, AO 1)
/// on `threads` threads (rows handed out one at a time; the result does not depend on it).
pub fn render_with(scene: &GtScene, width: u32, height: u32, spp: u32, threads: usize) -> GroundTruth {
    assert!(width > 0 && height > 0, "empty image");
    if spp > 0 {
        strata(spp);
    }
    let camera = scene.camera(width, height);
    let next = std::sync::atomic::AtomicU32::new(0);
    let mut rows: Vec<Option<Vec<Px>>> = vec![None; height as usize];
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let py = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if py >= height {
                            break done;
                        }
                        let row: Vec<Px> = (0..width)
                            .map(|px| shade(scene, &camera, width, height, px, py, spp))
                            .collect();
                        done.push((py, row));
                    }
                })
            })
            .collect();
        for w in workers {
            for (py, row) in w.join().expect("ground-truth worker panicked") {
                rows[py as usize] = Some(row);
            }
        }
    });
    let n = width as usize * height as usize;
    let mut gt = GroundTruth {
        kind: scene.kind,
        width,
        height,
        spp,
        radius: scene.radius as f32,
        camera,
        depth: Vec::with_capacity(n),
        normals: Vec::with_capacity(n),
        positions: Vec::with_capacity(n),
        ao: Vec::with_capacity(n),
        obscurance: Vec::with_capacity(n),
    };
    for p in rows.into_iter().flat_map(|r| r.expect("every row rendered")) {
        gt.depth.push(p.depth);
        gt.normals.push(p.normal);
        gt.positions.push(p.pos);
        gt.ao.push(p.ao);
        gt.obscurance.push(p.obs);
    }
    gt
}
