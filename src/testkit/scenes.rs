//! Synthetic scenes, ray-traced analytically in f64: hardware depth plus view-space normals.
//!
//! View space: x right, y up, z forward (positive into the screen), eye at the origin. The
//! projection is the exact one (horizontal half-FOV tangent = aspect · tan(fov / 2)), so
//! positions rebuilt with [`FovMode::Exact`](crate::hdao::FovMode::Exact) lie on the traced
//! surfaces up to the precision of the stored depth.

use crate::hdao::{hardware_depth, Camera};

/// The scenes the tests and examples use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// A plane z = 5 facing the camera and filling the view: no occlusion anywhere.
    FlatWall,
    /// A floor y = −1 meeting a back wall z = 8 at a right angle; sky above the wall top y = 3.
    Corner,
    /// Eight steps (0.3 high, 0.6 deep, x in [−3, 3]) rising away from z = 3, y = −1.5; sky around.
    Stairs,
    /// A closed room (floor, ceiling, back and side walls) with a box and a sphere on the floor.
    Room,
}

impl SceneKind {
    pub fn all() -> [SceneKind; 4] {
        [
            SceneKind::FlatWall,
            SceneKind::Corner,
            SceneKind::Stairs,
            SceneKind::Room,
        ]
    }

    pub fn name(&self) -> &'static str {
        match self {
            SceneKind::FlatWall => "flat_wall",
            SceneKind::Corner => "corner",
            SceneKind::Stairs => "stairs",
            SceneKind::Room => "room",
        }
    }
}

/// One rendered scene.
#[derive(Clone, Debug)]
pub struct Scene {
    pub kind: SceneKind,
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    /// Hardware depth in [0, 1], row-major, row 0 = top of the image; exactly 1.0 is sky.
    pub depth: Vec<f32>,
    /// View-space unit geometric normal facing the camera, raw signed xyz, w = 0;
    /// (0, 0, 0, 0) for sky.
    pub normals: Vec<[f32; 4]>,
}

/// The camera of every scene: AMD's sample (FOV π/4 vertical, near 0.1, far 1000) with
/// aspect = width / height.
pub fn camera(width: u32, height: u32) -> Camera {
    Camera {
        fov: std::f32::consts::FRAC_PI_4,
        aspect: width as f32 / height as f32,
        near: 0.1,
        far: 1000.0,
    }
}

/// Largest f32 below 1, so geometry never reads as sky.
const MAX_GEOMETRY_DEPTH: f32 = 0.999_999_94;

/// Renders `kind` at `width` × `height`.
pub fn render(kind: SceneKind, width: u32, height: u32) -> Scene {
    assert!(width > 0 && height > 0, "empty image");
    let camera = camera(width, height);
    let n = width as usize * height as usize;
    let mut depth = Vec::with_capacity(n);
    let mut normals = Vec::with_capacity(n);
    for py in 0..height {
        for px in 0..width {
            let dir = ray_dir(&camera, width, height, px, py);
            match trace(kind, dir) {
                Some(hit) => {
                    let z = hit.t * dir[2];
                    let d = (hardware_depth(&camera, z) as f32).clamp(0.0, MAX_GEOMETRY_DEPTH);
                    depth.push(d);
                    normals.push([hit.n[0] as f32, hit.n[1] as f32, hit.n[2] as f32, 0.0]);
                }
                None => {
                    depth.push(1.0);
                    normals.push([0.0; 4]);
                }
            }
        }
    }
    Scene {
        kind,
        width,
        height,
        camera,
        depth,
        normals,
    }
}

/// Normals stored the way a UNORM target holds them: n · 0.5 + 0.5 per xyz, w kept.
pub fn encode_normals_unorm(n: &[[f32; 4]]) -> Vec<[f32; 4]> {
    n.iter()
        .map(|v| [v[0] * 0.5 + 0.5, v[1] * 0.5 + 0.5, v[2] * 0.5 + 0.5, v[3]])
        .collect()
}

/// The (unnormalised, z = 1) view ray through the centre of pixel (px, py).
fn ray_dir(camera: &Camera, width: u32, height: u32, px: u32, py: u32) -> [f64; 3] {
    let tan_v = (camera.fov as f64 * 0.5).tan();
    let tan_h = camera.aspect as f64 * tan_v;
    let ndc_x = (px as f64 + 0.5) * 2.0 / width as f64 - 1.0;
    let ndc_y = (py as f64 + 0.5) * 2.0 / height as f64 - 1.0;
    [ndc_x * tan_h, -ndc_y * tan_v, 1.0]
}

#[derive(Clone, Copy, Debug)]
struct Hit {
    /// Ray parameter (the ray is t · dir from the eye).
    t: f64,
    /// Unit normal facing the eye.
    n: [f64; 3],
}

fn nearest(a: Option<Hit>, b: Option<Hit>) -> Option<Hit> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.t < x.t { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

fn trace(kind: SceneKind, d: [f64; 3]) -> Option<Hit> {
    match kind {
        SceneKind::FlatWall => plane_z(d, 5.0),
        SceneKind::Corner => corner(d),
        SceneKind::Stairs => stairs(d),
        SceneKind::Room => room(d),
    }
}

fn plane_z(d: [f64; 3], z: f64) -> Option<Hit> {
    if d[2] <= 0.0 {
        return None;
    }
    Some(Hit {
        t: z / d[2],
        n: [0.0, 0.0, -1.0],
    })
}

fn corner(d: [f64; 3]) -> Option<Hit> {
    const FLOOR_Y: f64 = -1.0;
    const WALL_Z: f64 = 8.0;
    const WALL_TOP: f64 = 3.0;
    if d[1] < 0.0 {
        let t = FLOOR_Y / d[1];
        if t * d[2] <= WALL_Z {
            return Some(Hit {
                t,
                n: [0.0, 1.0, 0.0],
            });
        }
    }
    let t = WALL_Z / d[2];
    let y = t * d[1];
    // Below the floor level is impossible here: such a ray met the floor before z = 8.
    if y <= WALL_TOP {
        Some(Hit {
            t,
            n: [0.0, 0.0, -1.0],
        })
    } else {
        None
    }
}

fn stairs(d: [f64; 3]) -> Option<Hit> {
    const STEPS: usize = 8;
    const RISE: f64 = 0.3;
    const RUN: f64 = 0.6;
    const Z0: f64 = 3.0;
    const Y0: f64 = -1.5;
    // The solid staircase as a union of boxes, one per step, each from the base up to its tread.
    // The nearest entry point of the union is the nearest entry point over the boxes.
    let mut best = None;
    for i in 0..STEPS {
        let lo = [-3.0, Y0, Z0 + RUN * i as f64];
        let hi = [3.0, Y0 + RISE * (i + 1) as f64, Z0 + RUN * (i + 1) as f64];
        best = nearest(best, box_entry(d, lo, hi));
    }
    best
}

fn room(d: [f64; 3]) -> Option<Hit> {
    let inf = f64::INFINITY;
    let walls = box_exit(d, [-3.0, -1.0, -inf], [3.0, 2.0, 9.0]);
    let block = box_entry(d, [-1.8, -1.0, 4.5], [-0.6, 0.2, 5.7]);
    let ball = sphere(d, [1.2, -0.3, 5.0], 0.7);
    nearest(nearest(walls, block), ball)
}

/// Entry into an axis-aligned box for a ray from the origin outside it.
fn box_entry(d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> Option<Hit> {
    let mut t_in = f64::NEG_INFINITY;
    let mut t_out = f64::INFINITY;
    let mut axis = 0;
    for a in 0..3 {
        if d[a] == 0.0 {
            if lo[a] > 0.0 || hi[a] < 0.0 {
                return None;
            }
            continue;
        }
        let (mut t0, mut t1) = (lo[a] / d[a], hi[a] / d[a]);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        if t0 > t_in {
            t_in = t0;
            axis = a;
        }
        t_out = t_out.min(t1);
    }
    if t_in > t_out || t_in <= 0.0 {
        return None;
    }
    let mut n = [0.0; 3];
    n[axis] = -d[axis].signum();
    Some(Hit { t: t_in, n })
}

/// Exit from an axis-aligned box that contains the origin; the normal points inward.
fn box_exit(d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> Option<Hit> {
    let mut t_out = f64::INFINITY;
    let mut axis = 3;
    for a in 0..3 {
        let t = if d[a] > 0.0 {
            hi[a] / d[a]
        } else if d[a] < 0.0 {
            lo[a] / d[a]
        } else {
            continue;
        };
        if t < t_out {
            t_out = t;
            axis = a;
        }
    }
    if axis == 3 || !t_out.is_finite() {
        return None;
    }
    let mut n = [0.0; 3];
    n[axis] = -d[axis].signum();
    Some(Hit { t: t_out, n })
}

/// Nearest hit on a sphere the origin lies outside of.
fn sphere(d: [f64; 3], c: [f64; 3], r: f64) -> Option<Hit> {
    let a = dot(d, d);
    let b = dot(d, c);
    let disc = b * b - a * (dot(c, c) - r * r);
    if disc < 0.0 {
        return None;
    }
    let t = (b - disc.sqrt()) / a;
    if t <= 0.0 {
        return None;
    }
    let p = [t * d[0] - c[0], t * d[1] - c[1], t * d[2] - c[2]];
    let l = dot(p, p).sqrt();
    Some(Hit {
        t,
        n: [p[0] / l, p[1] / l, p[2] / l],
    })
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdao::{is_sky, CameraConstants, FovMode};

    const W: u32 = 256;
    const H: u32 = 144;

    #[test]
    fn names_and_all() {
        let names: Vec<_> = SceneKind::all().iter().map(|k| k.name()).collect();
        assert_eq!(names, ["flat_wall", "corner", "stairs", "room"]);
    }

    #[test]
    fn depth_round_trips_to_z() {
        for kind in SceneKind::all() {
            let s = render(kind, W, H);
            let k = CameraConstants::new(&s.camera, FovMode::Exact);
            let mut checked = 0;
            for py in 0..H {
                for px in 0..W {
                    let i = (py * W + px) as usize;
                    let dir = ray_dir(&s.camera, W, H, px, py);
                    match trace(kind, dir) {
                        Some(hit) => {
                            let z = hit.t * dir[2];
                            let back = k.view_z(s.depth[i]);
                            assert!(
                                (back - z).abs() <= 1e-4 * z,
                                "{kind:?} ({px},{py}): {z} vs {back}"
                            );
                            assert!(!is_sky(s.depth[i]));
                            checked += 1;
                        }
                        None => assert_eq!(s.depth[i], 1.0),
                    }
                }
            }
            assert!(checked > 0);
        }
    }

    #[test]
    fn sky_where_expected() {
        let sky = |kind| {
            render(kind, W, H)
                .depth
                .iter()
                .filter(|&&d| d == 1.0)
                .count()
        };
        assert_eq!(sky(SceneKind::FlatWall), 0);
        assert_eq!(sky(SceneKind::Room), 0);
        assert!(sky(SceneKind::Corner) > 0);
        assert!(sky(SceneKind::Stairs) > 0);
        // The corner's sky is a strip across the top only.
        let s = render(SceneKind::Corner, W, H);
        assert!(s.depth[..W as usize].iter().all(|&d| d == 1.0));
        assert!(s.depth[(H as usize - 1) * W as usize..]
            .iter()
            .all(|&d| d < 1.0));
    }

    #[test]
    fn normals_are_unit_and_face_the_camera() {
        for kind in SceneKind::all() {
            let s = render(kind, W, H);
            let mut seen = [false; 6];
            for py in 0..H {
                for px in 0..W {
                    let i = (py * W + px) as usize;
                    let n = s.normals[i];
                    if s.depth[i] == 1.0 {
                        assert_eq!(n, [0.0; 4]);
                        continue;
                    }
                    let len = ((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) as f64).sqrt();
                    assert!((len - 1.0).abs() < 1e-6, "{kind:?} ({px},{py}) {n:?}");
                    assert_eq!(n[3], 0.0);
                    let d = ray_dir(&s.camera, W, H, px, py);
                    let facing = n[0] as f64 * d[0] + n[1] as f64 * d[1] + n[2] as f64 * d[2];
                    assert!(facing < 0.0, "{kind:?} ({px},{py}) {n:?}");
                    for (a, slot) in seen.chunks_mut(2).enumerate() {
                        if n[a] > 0.99 {
                            slot[0] = true;
                        }
                        if n[a] < -0.99 {
                            slot[1] = true;
                        }
                    }
                }
            }
            // Every scene shows a camera-facing wall; the room shows all five inner faces.
            assert!(seen[5], "{kind:?}");
            if kind == SceneKind::Room {
                assert_eq!(seen, [true, true, true, true, false, true], "{kind:?}");
            }
            if kind == SceneKind::Stairs || kind == SceneKind::Corner {
                assert!(seen[2], "{kind:?} shows no tread/floor");
            }
        }
    }

    #[test]
    fn unorm_encoding() {
        let e = encode_normals_unorm(&[[0.0, 1.0, -1.0, 0.25]]);
        assert_eq!(e, vec![[0.5, 1.0, 0.0, 0.25]]);
    }
}
