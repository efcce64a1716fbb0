//! The triangle-mesh ground-truth scenes (`GtKind::meshes()`): the Stanford bunny in a room,
//! a colonnaded atrium from three cameras, a pile of boxes and spheres, and cliffs with
//! overhangs. World space, y up, metres. Each scene is one mesh (one BVH); the procedural
//! ones are deterministic (fixed constants and `trace::uniform` draws).

use super::geom::{Geometry, Object, Prim, Rigid};
use super::mesh::{Mesh, MeshBuilder};
use super::scenes::Def;
use super::trace::uniform;
use glam::{dvec3, DVec3};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// The bunny's OBJ text (testdata/README.md says where it comes from).
pub const BUNNY_OBJ: &str = include_str!("../../../testdata/bunny.obj");

fn mesh_geometry(mesh: Mesh) -> Geometry {
    Geometry::new(vec![Object::group(vec![Prim::Mesh(Arc::new(mesh), Rigid::IDENTITY)])])
}

/// Draws for the procedural scenes: `key` names the scene, the counter advances.
struct Draw(u64, u64);
impl Draw {
    fn next(&mut self) -> f64 {
        self.1 += 1;
        uniform(self.0, self.1)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

// ---- bunny room ----------------------------------------------------------------------------

/// Room half extent (x, z) and height.
pub const BUNNY_ROOM_HALF: f64 = 2.5;
pub const BUNNY_ROOM_HEIGHT: f64 = 2.6;
/// The bunny's scale from its file's units and where its base centre stands.
const BUNNY_SCALE: f64 = 0.09;
const BUNNY_AT: DVec3 = dvec3(1.5, 0.0, 1.55);

pub(super) fn bunny_room() -> Def {
    let (h, ht) = (BUNNY_ROOM_HALF, BUNNY_ROOM_HEIGHT);
    let mut b = MeshBuilder::new();
    b.cuboid(dvec3(0.0, ht * 0.5, 0.0), [DVec3::X, DVec3::Y, DVec3::Z], [h, ht * 0.5, h], true);
    // Turned to show its side to the camera; its lowest vertex (y = −0.003149) on the floor.
    let (s, c) = (2.3f64).sin_cos();
    b.obj(BUNNY_OBJ, |p| {
        let q = (p + dvec3(0.0, 0.003149, 0.0)) * BUNNY_SCALE;
        BUNNY_AT + dvec3(c * q.x + s * q.z, q.y, -s * q.x + c * q.z)
    })
    .expect("testdata/bunny.obj is valid");
    // A box 5 cm off the right wall (a narrow slot) and a rotated one by the back wall.
    b.aabb(dvec3(1.9, 0.0, 0.45), dvec3(2.45, 0.55, 1.0));
    b.box_yaw_tilt(dvec3(0.55, 0.2, 2.05), [0.3, 0.2, 0.25], 0.4, 0.0);
    Def {
        fov_deg: 55.0,
        near: 0.05,
        far: 50.0,
        eye: dvec3(-0.3, 1.25, -0.45),
        target: dvec3(1.6, 0.4, 1.5),
        radius: 0.5,
        geometry: mesh_geometry(b.finish()),
    }
}

// ---- atrium --------------------------------------------------------------------------------

/// The courtyard: x ∈ ±ATRIUM_X, z ∈ ±ATRIUM_Z, surrounded by the arcade's column lines.
pub const ATRIUM_X: f64 = 10.0;
pub const ATRIUM_Z: f64 = 7.0;
/// Outer walls of the galleries.
const OUTER_X: f64 = 13.0;
const OUTER_Z: f64 = 10.0;
/// Springing line of the arches (top of the capitals), top of the arcade wall, upper floor.
const SPRING: f64 = 3.15;
const ARCADE_TOP: f64 = 4.6;
const UPPER_FLOOR: f64 = 4.9;
/// Springing line and radius of the courtyard's barrel vault.
const VAULT_SPRING: f64 = 9.0;
/// Half depth of the arcade wall, half width of the abaci.
const WALL_HALF: f64 = 0.35;
const ABACUS_HALF: f64 = 0.4;

/// One column at `p` on the floor: plinth, base, a shaft with entasis, capital, abacus.
fn column(b: &mut MeshBuilder, p: DVec3) {
    b.aabb(p + dvec3(-0.35, 0.0, -0.35), p + dvec3(0.35, 0.25, 0.35));
    b.cylinder(p + dvec3(0.0, 0.25, 0.0), p + dvec3(0.0, 0.35, 0.0), 0.3, 32, 1);
    b.grid(32, 12, |u, v| {
        let r = 0.22 * (1.0 - 0.12 * v);
        let (s, c) = (TAU * u).sin_cos();
        p + dvec3(c * r, 0.35 + 2.5 * v, -s * r)
    });
    // The capital: a flaring frustum under the abacus.
    b.grid(32, 3, |u, v| {
        let r = 0.194 + (0.32 - 0.194) * v * v;
        let (s, c) = (TAU * u).sin_cos();
        p + dvec3(c * r, 2.85 + 0.15 * v, -s * r)
    });
    b.aabb(
        p + dvec3(-ABACUS_HALF, 3.0, -ABACUS_HALF),
        p + dvec3(ABACUS_HALF, SPRING, ABACUS_HALF),
    );
}

/// The arcade wall over one bay, between column centres `a` and `b` (on the floor line):
/// the spandrels on both faces with the semicircular opening, the arch's intrados, the top.
/// `out` is the unit horizontal normal of the face towards the courtyard.
fn arch_bay(m: &mut MeshBuilder, a: DVec3, b: DVec3, out: DVec3) {
    let along = (b - a).normalize();
    let half = 0.5 * (b - a).length();
    let ri = half - ABACUS_HALF;
    let hgt = ARCADE_TOP - SPRING;
    let mid = (a + b) * 0.5 + DVec3::Y * SPRING;
    let at = |x: f64, y: f64, w: f64| mid + along * x + DVec3::Y * y + out * w;
    // Spandrel: from the arc radially out to the bay's rectangle, in three θ ranges so the
    // rectangle's corners are grid points.
    let tc = hgt.atan2(half);
    let boundary = |th: f64| {
        let (s, c) = th.sin_cos();
        let t = if c.abs() * hgt > s * half { half / c.abs() } else { hgt / s };
        (c * t, s * t)
    };
    for (t0, t1, n) in [(0.0, tc, 12), (tc, PI - tc, 24), (PI - tc, PI, 12)] {
        for side in [1.0, -1.0] {
            m.grid(n, 3, |u, v| {
                // The courtyard face runs θ one way, the back face the other: both outward.
                let th = if side > 0.0 { t1 + (t0 - t1) * u } else { t0 + (t1 - t0) * u };
                let (bx, by) = boundary(th);
                let (ax, ay) = (ri * th.cos(), ri * th.sin());
                at(ax + (bx - ax) * v, ay + (by - ay) * v, side * WALL_HALF)
            });
        }
    }
    // The intrados, facing down into the opening.
    m.grid(48, 2, |u, v| {
        let th = PI * u;
        at(ri * th.cos(), ri * th.sin(), WALL_HALF * (1.0 - 2.0 * v))
    });
    // The strips over the abaci from the column line to the arch foot.
    for s in [1.0, -1.0] {
        let (x0, x1) = (s * ri, s * half);
        let (x0, x1) = if s > 0.0 { (x0, x1) } else { (x1, x0) };
        m.quad(at(x0, 0.0, WALL_HALF), at(x0, 0.0, -WALL_HALF), at(x1, 0.0, -WALL_HALF), at(x1, 0.0, WALL_HALF));
    }
}

/// A hanging cloth: top edge from `a` to `b`, `drop` long, pleats of `amp` along `n`
/// (`pleats` of them), swaying `sway` at the bottom; a two-sided sheet.
#[allow(clippy::too_many_arguments)]
fn cloth(m: &mut MeshBuilder, a: DVec3, b: DVec3, n: DVec3, drop: f64, pleats: f64, amp: f64, sway: f64, res: (usize, usize)) {
    m.grid(res.0, res.1, |u, v| {
        let fold = amp * (TAU * pleats * u).sin() * (0.55 + 0.45 * v);
        let sw = sway * v * v * (1.3 * u + 0.4).sin();
        a + (b - a) * u - DVec3::Y * (drop * v) + n * (fold + sw)
    });
}

/// The atrium's geometry (one mesh).
pub fn atrium_mesh() -> Mesh {
    let mut m = MeshBuilder::new();
    // Floor, outer walls, and the upper galleries' ceiling around the vault's opening.
    let (ox, oz, top) = (OUTER_X, OUTER_Z, VAULT_SPRING);
    m.quad(dvec3(-ox, 0.0, -oz), dvec3(-ox, 0.0, oz), dvec3(ox, 0.0, oz), dvec3(ox, 0.0, -oz));
    for (a, b) in [((-ox, -oz), (ox, -oz)), ((ox, -oz), (ox, oz)), ((ox, oz), (-ox, oz)), ((-ox, oz), (-ox, -oz))] {
        let (a, b) = (dvec3(a.0, 0.0, a.1), dvec3(b.0, 0.0, b.1));
        m.quad(a, b, b + DVec3::Y * top, a + DVec3::Y * top);
    }
    for (lo, hi) in [
        ((-ox, -oz), (ox, -ATRIUM_Z)),
        ((-ox, ATRIUM_Z), (ox, oz)),
        ((-ox, -ATRIUM_Z), (-ATRIUM_X, ATRIUM_Z)),
        ((ATRIUM_X, -ATRIUM_Z), (ox, ATRIUM_Z)),
    ] {
        m.quad(dvec3(lo.0, top, lo.1), dvec3(hi.0, top, lo.1), dvec3(hi.0, top, hi.1), dvec3(lo.0, top, hi.1));
    }
    // Column lines: 9 columns along each long side (bays of 2.5), 7 along each short one.
    let (nx, nz) = (8usize, 6usize);
    let px = |i: usize| -ATRIUM_X + 2.0 * ATRIUM_X * i as f64 / nx as f64;
    let pz = |j: usize| -ATRIUM_Z + 2.0 * ATRIUM_Z * j as f64 / nz as f64;
    let mut cols = Vec::new();
    for i in 0..=nx {
        cols.push(dvec3(px(i), 0.0, -ATRIUM_Z));
        cols.push(dvec3(px(i), 0.0, ATRIUM_Z));
    }
    for j in 1..nz {
        cols.push(dvec3(-ATRIUM_X, 0.0, pz(j)));
        cols.push(dvec3(ATRIUM_X, 0.0, pz(j)));
    }
    for &c in &cols {
        column(&mut m, c);
    }
    for i in 0..nx {
        arch_bay(&mut m, dvec3(px(i), 0.0, -ATRIUM_Z), dvec3(px(i + 1), 0.0, -ATRIUM_Z), DVec3::Z);
        arch_bay(&mut m, dvec3(px(i + 1), 0.0, ATRIUM_Z), dvec3(px(i), 0.0, ATRIUM_Z), DVec3::NEG_Z);
    }
    for j in 0..nz {
        arch_bay(&mut m, dvec3(-ATRIUM_X, 0.0, pz(j + 1)), dvec3(-ATRIUM_X, 0.0, pz(j)), DVec3::X);
        arch_bay(&mut m, dvec3(ATRIUM_X, 0.0, pz(j)), dvec3(ATRIUM_X, 0.0, pz(j + 1)), DVec3::NEG_X);
    }
    // Where the long and short arcade walls meet over a corner column.
    for (x, z) in [(-ATRIUM_X, -ATRIUM_Z), (ATRIUM_X, -ATRIUM_Z), (-ATRIUM_X, ATRIUM_Z), (ATRIUM_X, ATRIUM_Z)] {
        let h = dvec3(WALL_HALF, 0.0, WALL_HALF);
        m.aabb(dvec3(x, SPRING, z) - h, dvec3(x, ARCADE_TOP, z) + h);
    }
    // The slab over the ground-floor galleries: its underside (their ceiling), its edge over
    // the arcade, the upper floor; four pieces around the courtyard's opening.
    let (ix, iz) = (ATRIUM_X - WALL_HALF, ATRIUM_Z - WALL_HALF);
    let slabs = [
        (dvec3(-OUTER_X, 0.0, -OUTER_Z), dvec3(OUTER_X, 0.0, -iz)),
        (dvec3(-OUTER_X, 0.0, iz), dvec3(OUTER_X, 0.0, OUTER_Z)),
        (dvec3(-OUTER_X, 0.0, -iz), dvec3(-ix, 0.0, iz)),
        (dvec3(ix, 0.0, -iz), dvec3(OUTER_X, 0.0, iz)),
    ];
    for (lo, hi) in slabs {
        m.aabb(dvec3(lo.x, ARCADE_TOP, lo.z), dvec3(hi.x, UPPER_FLOOR, hi.z));
    }
    // The balustrade on the upper floor's edge: balusters every 0.2 (thin poles) under a rail.
    let rail_y = UPPER_FLOOR + 0.95;
    let mut edge = |a: DVec3, b: DVec3| {
        let n = ((b - a).length() / 0.2).round() as usize;
        for k in 0..n {
            let p = a + (b - a) * ((k as f64 + 0.5) / n as f64);
            m.cylinder(dvec3(p.x, UPPER_FLOOR, p.z), dvec3(p.x, rail_y, p.z), 0.035, 10, 1);
        }
        let d = (b - a).normalize();
        let side = dvec3(-d.z, 0.0, d.x) * 0.06;
        let lo = a.min(b) - side.abs();
        let hi = a.max(b) + side.abs();
        m.aabb(dvec3(lo.x, rail_y, lo.z), dvec3(hi.x, rail_y + 0.08, hi.z));
    };
    let (ex, ez) = (ix + 0.15, iz + 0.15);
    edge(dvec3(-ex, 0.0, -ez), dvec3(ex, 0.0, -ez));
    edge(dvec3(-ex, 0.0, ez), dvec3(ex, 0.0, ez));
    edge(dvec3(-ex, 0.0, -ez + 0.2), dvec3(-ex, 0.0, ez - 0.2));
    edge(dvec3(ex, 0.0, -ez + 0.2), dvec3(ex, 0.0, ez - 0.2));
    // The barrel vault over the courtyard (axis along x, radius = the courtyard's half depth),
    // its end lunettes, and a transverse rib over every column pair of the long sides.
    let rv = ATRIUM_Z;
    m.grid(160, 96, |u, v| {
        let th = PI * v;
        dvec3(ATRIUM_X - 2.0 * ATRIUM_X * u, VAULT_SPRING + rv * th.sin(), rv * th.cos())
    });
    for s in [1.0, -1.0] {
        m.grid(48, 8, |u, v| {
            let th = PI * u;
            let r = rv * v;
            dvec3(s * ATRIUM_X, VAULT_SPRING + r * th.sin(), s * r * th.cos())
        });
    }
    for i in 1..nx {
        let x = px(i);
        let (w, d) = (0.15, 0.25);
        let arc = |th: f64, r: f64, dx: f64| dvec3(x + dx, VAULT_SPRING + r * th.sin(), r * th.cos());
        m.grid(64, 1, |u, v| arc(PI * u, rv - d, w * (1.0 - 2.0 * v)));
        m.grid(64, 1, |u, v| arc(PI * u, rv - d * (1.0 - v), w));
        m.grid(64, 1, |u, v| arc(PI * u, rv - d * v, -w));
    }
    // The courtyard: a basin with a sphere on it, four banner poles with cross bars, cloth
    // banners and a thin wire between them.
    m.cylinder(dvec3(0.0, 0.0, 0.0), dvec3(0.0, 0.45, 0.0), 1.2, 64, 2);
    m.sphere(dvec3(0.0, 0.85, 0.0), 0.4, 32, 16);
    let poles = [dvec3(-5.0, 0.0, -3.5), dvec3(5.0, 0.0, -3.5), dvec3(-5.0, 0.0, 3.5), dvec3(5.0, 0.0, 3.5)];
    for (k, &p) in poles.iter().enumerate() {
        m.cylinder(p, p + DVec3::Y * 7.0, 0.045, 12, 4);
        let bar = dvec3(0.85, 0.0, 0.0);
        let top = p + DVec3::Y * 6.6;
        m.cylinder(top - bar, top + bar, 0.025, 8, 1);
        let sway = if k % 2 == 0 { 0.25 } else { -0.2 };
        cloth(&mut m, top - bar * 0.92 - DVec3::Y * 0.03, top + bar * 0.92 - DVec3::Y * 0.03, DVec3::Z, 3.6, 3.0, 0.05, sway, (40, 60));
    }
    for (a, b) in [(poles[0], poles[1]), (poles[2], poles[3]), (poles[0], poles[2]), (poles[1], poles[3])] {
        m.cylinder(a + DVec3::Y * 6.9, b + DVec3::Y * 6.9, 0.012, 6, 1);
    }
    // Curtains in three bays of the near long side and two of the right short side, hung just
    // inside the arcade from rods under the arch crowns, pleated.
    for i in [1usize, 2, 5] {
        let (a, b) = (px(i) + ABACUS_HALF + 0.05, px(i + 1) - ABACUS_HALF - 0.05);
        let z = -ATRIUM_Z - WALL_HALF - 0.12;
        m.cylinder(dvec3(a - 0.1, 3.95, z), dvec3(b + 0.1, 3.95, z), 0.02, 8, 1);
        cloth(&mut m, dvec3(a, 3.93, z), dvec3(b, 3.93, z), DVec3::Z, 3.88, 9.0, 0.06, 0.0, (120, 60));
    }
    for j in [2usize, 3] {
        let (a, b) = (pz(j) + ABACUS_HALF + 0.05, pz(j + 1) - ABACUS_HALF - 0.05);
        let x = ATRIUM_X + WALL_HALF + 0.12;
        m.cylinder(dvec3(x, 3.95, a - 0.1), dvec3(x, 3.95, b + 0.1), 0.02, 8, 1);
        cloth(&mut m, dvec3(x, 3.93, a), dvec3(x, 3.93, b), DVec3::X, 3.88, 8.0, 0.06, 0.0, (110, 60));
    }
    // Benches and door frames along the ground floor's outer walls.
    for i in 0..nx {
        let x = 0.5 * (px(i) + px(i + 1));
        m.aabb(dvec3(x - 0.8, 0.0, -OUTER_Z + 0.05), dvec3(x + 0.8, 0.45, -OUTER_Z + 0.5));
        m.aabb(dvec3(x - 0.7, 0.0, OUTER_Z - 0.12), dvec3(x - 0.55, 2.3, OUTER_Z));
        m.aabb(dvec3(x + 0.55, 0.0, OUTER_Z - 0.12), dvec3(x + 0.7, 2.3, OUTER_Z));
        m.aabb(dvec3(x - 0.7, 2.3, OUTER_Z - 0.12), dvec3(x + 0.7, 2.45, OUTER_Z));
    }
    m.finish()
}

/// The atrium from camera 0 (courtyard floor), 1 (ground-floor gallery) or 2 (upper gallery).
pub(super) fn atrium(camera: usize) -> Def {
    let (fov_deg, eye, target) = match camera {
        0 => (60.0, dvec3(-8.5, 1.7, -5.5), dvec3(4.0, 5.0, 3.0)),
        1 => (60.0, dvec3(-11.8, 1.6, -8.6), dvec3(6.0, 1.4, -7.0)),
        _ => (65.0, dvec3(11.8, 6.6, 8.6), dvec3(-3.0, 2.5, -2.0)),
    };
    Def { fov_deg, near: 0.1, far: 200.0, eye, target, radius: 1.0, geometry: mesh_geometry(atrium_mesh()) }
}

// ---- pile ----------------------------------------------------------------------------------

/// Objects in the pile.
pub const PILE_COUNT: usize = 520;
/// The pile lies within this distance of the origin (x, z).
pub const PILE_RADIUS: f64 = 3.0;

pub(super) fn pile() -> Def {
    let mut m = MeshBuilder::new();
    m.quad(dvec3(-30.0, 0.0, -30.0), dvec3(-30.0, 0.0, 30.0), dvec3(30.0, 0.0, 30.0), dvec3(30.0, 0.0, -30.0));
    let mut rng = Draw(0x5049_4c45, 0);
    // Dropped one by one at a random place: each rests on the bounding spheres of those already
    // there (or on the ground), so the centre grows into a mound; boxes may interpenetrate a
    // little, which only makes the pile denser.
    let mut placed: Vec<(DVec3, f64)> = Vec::new();
    for k in 0..PILE_COUNT {
        let r0 = PILE_RADIUS * rng.next().sqrt();
        let phi = TAU * rng.next();
        let (x, z) = (r0 * phi.cos(), r0 * phi.sin());
        let sphere = k % 2 == 0;
        let size = rng.range(0.07, 0.3);
        let half = [size, size * rng.range(0.5, 1.0), size * rng.range(0.6, 1.2)];
        let (yaw, tilt) = (TAU * rng.next(), rng.range(-0.6, 0.6));
        // Half the object's height: where it rests on the ground, and its stacking radius.
        let bound = if sphere { size } else { tilt.cos() * half[1] + tilt.sin().abs() * half[2] };
        let mut y = bound;
        for &(c, r) in &placed {
            let dx = dvec3(c.x - x, 0.0, c.z - z).length();
            let reach = 0.75 * (r + bound);
            if dx < reach {
                y = y.max(c.y + (reach * reach - dx * dx).sqrt());
            }
        }
        let c = dvec3(x, y, z);
        if sphere {
            m.sphere(c, size, 24, 12);
        } else {
            m.box_yaw_tilt(c, half, yaw, tilt);
        }
        placed.push((c, bound));
    }
    Def {
        fov_deg: 50.0,
        near: 0.05,
        far: 200.0,
        eye: dvec3(4.6, 2.8, -4.1),
        target: dvec3(0.0, 0.45, 0.0),
        radius: 0.4,
        geometry: mesh_geometry(m.finish()),
    }
}

// ---- cliffs --------------------------------------------------------------------------------

/// A smooth deterministic noise: a sum of sines at incommensurate frequencies.
fn noise(x: f64, y: f64, seed: f64) -> f64 {
    let mut s = 0.0;
    for (k, (a, f)) in [(1.0, 0.31), (0.5, 0.73), (0.25, 1.61), (0.12, 3.7)].iter().enumerate() {
        let p = seed * (k as f64 + 1.3);
        s += a * ((f * x + p).sin() * (f * 1.17 * y + 2.1 * p).cos() + (f * 0.83 * (x + y) + 0.7 * p).sin()) * 0.5;
    }
    s
}

/// The cliff's profile across it (x towards the plateau, y up) at the along-cliff coordinate z,
/// as control points: the ground, an undercut foot, a bulge, an overhanging lip, the plateau.
/// The undercut deepens into a rock shelter around z = 3.
fn cliff_profile(z: f64) -> [(f64, f64); 10] {
    let shelter = (-((z - 3.0) / 3.5).powi(2)).exp();
    let under = 0.8 + 2.6 * shelter + 0.3 * noise(z, 0.0, 1.0);
    let lip = 1.0 + 0.6 * noise(z, 5.0, 2.0);
    [
        (-45.0, 0.0),
        (-12.0, 0.1),
        (-1.2, 0.0),
        (under, 1.2),
        (under + 0.4, 3.5),
        (0.8, 5.5),
        (-lip, 7.2),
        (-lip + 0.4, 8.4),
        (2.5, 9.0),
        (40.0, 10.0),
    ]
}

/// Catmull–Rom through the control points at parameter t ∈ [0, n − 1].
fn catmull(pts: &[(f64, f64)], t: f64) -> (f64, f64) {
    let n = pts.len();
    let i = (t.floor() as usize).min(n - 2);
    let f = t - i as f64;
    let p = |k: isize| pts[(i as isize + k).clamp(0, n as isize - 1) as usize];
    let (p0, p1, p2, p3) = (p(-1), p(0), p(1), p(2));
    let c = |a: f64, b: f64, c: f64, d: f64| {
        0.5 * (2.0 * b + (c - a) * f + (2.0 * a - 5.0 * b + 4.0 * c - d) * f * f + (3.0 * b - a - 3.0 * c + d) * f * f * f)
    };
    (c(p0.0, p1.0, p2.0, p3.0), c(p0.1, p1.1, p2.1, p3.1))
}

/// The along-cliff extent of the sheet.
pub const CLIFF_HALF_LENGTH: f64 = 45.0;

pub(super) fn cliffs() -> Def {
    let mut m = MeshBuilder::new();
    // The sheet: the profile swept along z with noise on it (less on the flat ground), more
    // samples per control segment on the cliff than on the long flat ends.
    let spans = [30.0, 40.0, 40.0, 40.0, 40.0, 40.0, 40.0, 40.0, 30.0];
    let total: f64 = spans.iter().sum();
    m.grid(total as usize, 360, |u, v| {
        let z = CLIFF_HALF_LENGTH * (2.0 * v - 1.0);
        let mut acc = u * total;
        let mut t = 0.0;
        for s in spans {
            if acc <= s {
                t += acc / s;
                break;
            }
            acc -= s;
            t += 1.0;
        }
        let pts = cliff_profile(z);
        let (x, y) = catmull(&pts, t.min(pts.len() as f64 - 1.0));
        let rough = if (1.5..=8.0).contains(&t) { 0.35 } else { 0.12 };
        dvec3(x + rough * noise(y * 1.3, z * 1.1, 3.0), y + rough * noise(z * 0.9, x * 1.4, 4.0), z)
    });
    // A rock arch on the ground in front of the cliff: a rough tube along a half ellipse whose
    // ends go into the ground.
    m.grid(140, 28, |u, v| {
        let ph = -0.3 + (PI + 0.6) * u;
        let c = dvec3(-5.0 + 0.6 * ph.sin(), 5.0 * ph.sin(), -3.0 - 4.2 * ph.cos());
        let tangent = dvec3(0.6 * ph.cos(), 5.0 * ph.cos(), 4.2 * ph.sin()).normalize();
        let side = DVec3::X.cross(tangent).normalize();
        let up = tangent.cross(side);
        let r = 0.95 - 0.35 * ph.sin().max(0.0) + 0.12 * noise(5.0 * u, 3.0 * v, 5.0);
        let (s, co) = (TAU * v).sin_cos();
        c + (side * co + up * s) * r
    });
    let mut rng = Draw(0x434c_4946, 0);
    for _ in 0..10 {
        let c = dvec3(rng.range(-10.0, -2.0), 0.0, rng.range(-8.0, 14.0));
        let r = rng.range(0.3, 1.4);
        let seed = rng.range(0.0, 10.0);
        m.grid(32, 16, |u, v| {
            let (th, ph) = (PI * v, TAU * u);
            let (st, ct) = if v == 0.0 || v == 1.0 { (0.0, 1.0 - 2.0 * v) } else { th.sin_cos() };
            let d = dvec3(st * ph.cos(), ct, st * ph.sin());
            c + d * (r * (1.0 + 0.18 * noise(3.0 * d.x + 2.0 * d.z, 3.0 * d.y, seed))) - DVec3::Y * (0.35 * r)
        });
    }
    Def {
        fov_deg: 60.0,
        near: 0.1,
        far: 500.0,
        eye: dvec3(-12.0, 2.0, 6.0),
        target: dvec3(0.0, 3.5, 1.5),
        radius: 1.5,
        geometry: mesh_geometry(m.finish()),
    }
}
