//! The ground-truth scenes: analytic geometry in world space (y up, metres-ish units), a
//! camera pose, and the world-space AO radius each one is traced with. `GtScene::new` moves the
//! geometry into the library's view space (x right, y up, z forward) once.
//!
//! Scales are picked for HDAO's defaults: the reject radius is 0.8 view units and the fade
//! starts at 0.8 − 1/6, so the AO radius of the room-scale scenes is 0.8–1.0.

use super::geom::{Geometry, Heightfield, Object, Prim, Rigid};
use super::meshscenes;
use crate::hdao::Camera;
use glam::{dvec3, DVec3};

/// The scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GtKind {
    /// A 10 × 3 × 10 room (the inside of a box) with a table on four legs, a cabinet against
    /// the back wall, a rotated sofa block, spheres on the floor and the table, a floor lamp
    /// (thin pole + ball) and a small rotated crate.
    Room,
    /// Twelve solid steps (rise 0.22, run 0.4, 3 wide) against a back wall and a left side wall,
    /// on a floor, seen from the front right.
    Stairs,
    /// 25 thin poles (radius 0.035, 0.25 apart) and two rails 0.37 in front of a wall, on
    /// the ground: thin occluders close to a background.
    Fence,
    /// A procedural heightfield (four sines + one V-creased ridge term) with eight half-buried
    /// rocks (spheres centred on the surface), to the horizon; sky above.
    Terrain,
    /// The inside corner of two walls and a floor, 0.4–1 units from the camera, with a small
    /// cube in the corner.
    CornerNear,
    /// A finite floor with boxes, spheres and a pole, all below the eye of a level camera: the
    /// upper half of the image is exactly sky.
    HalfSky,
    // The triangle-mesh scenes (`meshscenes`), not in `all()`.
    /// The Stanford bunny and two boxes in the corner of a 5 × 2.6 × 5 room.
    BunnyRoom,
    /// A colonnaded atrium (arcades of arches on columns, a barrel vault with ribs, a
    /// balustrade of thin balusters, banner poles with hanging cloth, curtains in the arches)
    /// seen from the courtyard floor.
    AtriumFloor,
    /// The same atrium from inside the ground-floor gallery, along the colonnade.
    AtriumGallery,
    /// The same atrium from the upper gallery, down across the balustrade (held out).
    AtriumBalcony,
    /// A dense pile of boxes and spheres on open ground.
    Pile,
    /// Cliffs with overhangs and a rock shelter, a rock arch and boulders: terrain that is no
    /// heightfield (held out).
    Cliffs,
}

impl GtKind {
    pub fn all() -> [GtKind; 6] {
        [
            GtKind::Room,
            GtKind::Stairs,
            GtKind::Fence,
            GtKind::Terrain,
            GtKind::CornerNear,
            GtKind::HalfSky,
        ]
    }
    /// The triangle-mesh scenes: real-world complexity, slower to trace, so not in `all()`
    /// (which the CI tests and benchmarks loop over).
    pub fn meshes() -> [GtKind; 6] {
        [
            GtKind::BunnyRoom,
            GtKind::AtriumFloor,
            GtKind::AtriumGallery,
            GtKind::AtriumBalcony,
            GtKind::Pile,
            GtKind::Cliffs,
        ]
    }
    /// `all()` then `meshes()`.
    pub fn every() -> Vec<GtKind> {
        GtKind::all().into_iter().chain(GtKind::meshes()).collect()
    }
    /// Scenes no tuner may use (presets, default parameters, thresholds): the ones a tuned
    /// result is reported on to show it generalises. `examples/tune.rs` and the trade-off
    /// benchmark must leave them out of every fit.
    pub fn held_out() -> [GtKind; 2] {
        [GtKind::AtriumBalcony, GtKind::Cliffs]
    }
    pub fn is_held_out(self) -> bool {
        GtKind::held_out().contains(&self)
    }
    pub fn name(self) -> &'static str {
        match self {
            GtKind::Room => "room",
            GtKind::Stairs => "stairs",
            GtKind::Fence => "fence",
            GtKind::Terrain => "terrain",
            GtKind::CornerNear => "corner_near",
            GtKind::HalfSky => "half_sky",
            GtKind::BunnyRoom => "bunny_room",
            GtKind::AtriumFloor => "atrium_floor",
            GtKind::AtriumGallery => "atrium_gallery",
            GtKind::AtriumBalcony => "atrium_balcony",
            GtKind::Pile => "pile",
            GtKind::Cliffs => "cliffs",
        }
    }
    /// Any scene of `every()` by its name.
    pub fn from_name(s: &str) -> Option<GtKind> {
        GtKind::every().into_iter().find(|k| k.name() == s)
    }
}

/// A scene ready to trace: geometry in view space, the camera's intrinsics and pose, the radius.
#[derive(Clone, Debug)]
pub struct GtScene {
    pub kind: GtKind,
    /// Vertical field of view, radians.
    pub fov: f32,
    pub near: f32,
    pub far: f32,
    /// World-space eye and look-at target (world up = +y).
    pub eye: [f64; 3],
    pub target: [f64; 3],
    /// World-space (= view-space: the camera is rigid) AO ray length.
    pub radius: f64,
    /// World → view transform.
    pub view: Rigid,
    /// The geometry in view space.
    pub geometry: Geometry,
}

impl GtScene {
    pub fn new(kind: GtKind) -> GtScene {
        let d = define(kind);
        let view = Rigid::look_at(d.eye, d.target);
        GtScene {
            kind,
            fov: d.fov_deg.to_radians(),
            near: d.near,
            far: d.far,
            eye: [d.eye.x, d.eye.y, d.eye.z],
            target: [d.target.x, d.target.y, d.target.z],
            radius: d.radius,
            view,
            geometry: d.geometry.transformed(&view),
        }
    }
    /// The same scene with every mesh in one BVH leaf: each ray tests every triangle (the
    /// brute-force reference the BVH is checked against).
    pub fn brute_force(&self) -> GtScene {
        let mut s = self.clone();
        for o in &mut s.geometry.objects {
            for p in &mut o.prims {
                if let Prim::Mesh(m, local) = p {
                    *p = Prim::Mesh(std::sync::Arc::new(m.brute_force()), *local);
                }
            }
        }
        s
    }
    /// Triangles that can be hit in the scene's meshes (0 for the analytic scenes).
    pub fn triangle_count(&self) -> usize {
        let prims = self.geometry.objects.iter().flat_map(|o| &o.prims);
        prims.map(|p| if let Prim::Mesh(m, _) = p { m.live_triangles() } else { 0 }).sum()
    }
    /// A view-space point back in world space.
    pub fn to_world(&self, p: [f32; 3]) -> DVec3 {
        let r = &self.view.rows;
        self.view.origin + r[0] * p[0] as f64 + r[1] * p[1] as f64 + r[2] * p[2] as f64
    }
    /// The library's camera for an image of `width` × `height` (aspect = width / height).
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        Camera {
            fov: self.fov,
            aspect: width as f32 / height as f32,
            near: self.near,
            far: self.far,
        }
    }
}

pub(super) struct Def {
    pub(super) fov_deg: f32,
    pub(super) near: f32,
    pub(super) far: f32,
    pub(super) eye: DVec3,
    pub(super) target: DVec3,
    pub(super) radius: f64,
    pub(super) geometry: Geometry,
}

fn g(objects: Vec<Object>) -> Geometry {
    Geometry::new(objects)
}
fn one(p: Prim) -> Object {
    Object::group(vec![p])
}

fn define(kind: GtKind) -> Def {
    match kind {
        GtKind::Room => room(),
        GtKind::Stairs => stairs(),
        GtKind::Fence => fence(),
        GtKind::Terrain => terrain(),
        GtKind::CornerNear => corner_near(),
        GtKind::HalfSky => half_sky(),
        GtKind::BunnyRoom => meshscenes::bunny_room(),
        GtKind::AtriumFloor => meshscenes::atrium(0),
        GtKind::AtriumGallery => meshscenes::atrium(1),
        GtKind::AtriumBalcony => meshscenes::atrium(2),
        GtKind::Pile => meshscenes::pile(),
        GtKind::Cliffs => meshscenes::cliffs(),
    }
}

fn room() -> Def {
    let mut table = vec![Prim::aabb(dvec3(0.6, 0.72, 0.5), dvec3(2.2, 0.78, 1.5))];
    for (x, z) in [(0.65, 0.55), (2.09, 0.55), (0.65, 1.39), (2.09, 1.39)] {
        table.push(Prim::aabb(dvec3(x, 0.0, z), dvec3(x + 0.06, 0.72, z + 0.06)));
    }
    table.push(Prim::sphere(dvec3(1.8, 0.98, 1.0), 0.2));
    Def {
        fov_deg: 60.0,
        near: 0.1,
        far: 100.0,
        eye: dvec3(-3.5, 1.7, -4.3),
        target: dvec3(1.0, 0.5, 2.5),
        radius: 1.0,
        geometry: g(vec![
            // The room: the inside of a box (the camera is in it).
            one(Prim::aabb(dvec3(-5.0, 0.0, -5.0), dvec3(5.0, 3.0, 5.0))),
            Object::group(table),
            one(Prim::aabb(dvec3(-4.2, 0.0, 4.4), dvec3(-2.4, 1.9, 5.0))),
            one(Prim::box_yaw(dvec3(-1.5, 0.4, 2.0), [1.0, 0.4, 0.45], 0.5)),
            one(Prim::sphere(dvec3(2.8, 0.5, 3.5), 0.5)),
            Object::group(vec![
                Prim::pole(dvec3(3.8, 0.0, -1.0), 1.6, 0.04),
                Prim::sphere(dvec3(3.8, 1.75, -1.0), 0.18),
            ]),
            one(Prim::box_yaw(dvec3(0.0, 0.25, 3.6), [0.25, 0.25, 0.25], 0.35)),
        ]),
    }
}

fn stairs() -> Def {
    let steps: Vec<Prim> = (0..12)
        .map(|i| Prim::aabb(dvec3(-1.5, 0.0, 1.0 + 0.4 * i as f64), dvec3(1.5, 0.22 * (i + 1) as f64, 6.0)))
        .collect();
    Def {
        fov_deg: 50.0,
        near: 0.1,
        far: 100.0,
        eye: dvec3(3.0, 2.2, -2.5),
        target: dvec3(-0.3, 1.0, 3.0),
        radius: 0.6,
        geometry: g(vec![
            one(Prim::quad(dvec3(0.0, 0.0, -2.0), dvec3(8.0, 0.0, 0.0), dvec3(0.0, 0.0, 8.0))),
            one(Prim::quad(dvec3(0.0, 2.5, 6.0), dvec3(8.0, 0.0, 0.0), dvec3(0.0, 2.5, 0.0))),
            one(Prim::quad(dvec3(-1.5, 2.5, -2.0), dvec3(0.0, 2.5, 0.0), dvec3(0.0, 0.0, 8.0))),
            Object::group(steps),
        ]),
    }
}

fn fence() -> Def {
    let mut fence: Vec<Prim> = (0..25)
        .map(|i| Prim::pole(dvec3(-3.0 + 0.25 * i as f64, 0.0, 5.6), 1.4, 0.035))
        .collect();
    for y in [0.3, 1.1] {
        fence.push(Prim::aabb(dvec3(-3.05, y, 5.635), dvec3(3.05, y + 0.06, 5.675)));
    }
    Def {
        fov_deg: 45.0,
        near: 0.1,
        far: 100.0,
        eye: dvec3(0.6, 1.3, 0.5),
        target: dvec3(-0.2, 0.8, 6.0),
        radius: 0.8,
        geometry: g(vec![
            one(Prim::quad(dvec3(0.0, 0.0, 12.0), dvec3(20.0, 0.0, 0.0), dvec3(0.0, 0.0, 18.0))),
            one(Prim::quad(dvec3(0.0, 1.25, 6.0), dvec3(8.0, 0.0, 0.0), dvec3(0.0, 1.25, 0.0))),
            Object::group(fence),
        ]),
    }
}

/// The terrain's height function (world space).
pub fn terrain_field() -> Heightfield {
    Heightfield {
        origin: dvec3(0.0, 0.0, 0.0),
        axes: [dvec3(1.0, 0.0, 0.0), dvec3(0.0, 1.0, 0.0), dvec3(0.0, 0.0, 1.0)],
        x_range: [-90.0, 90.0],
        z_range: [-12.0, 90.0],
        waves: vec![
            [1.4, 0.21, 0.13, 0.0],
            [0.7, -0.17, 0.43, 1.3],
            [0.35, 0.71, 0.52, 2.1],
            [0.15, -1.3, 1.1, 0.4],
        ],
        creases: vec![[0.6, 0.55, 0.25, 0.7]],
        base: 0.0,
    }
}

fn terrain() -> Def {
    let hf = terrain_field();
    let h = |x: f64, z: f64| hf.height(x, z).0;
    let rocks: Vec<Prim> = [
        (-2.0, 4.0, 0.6),
        (1.5, 6.0, 0.9),
        (3.5, 3.0, 0.4),
        (-4.5, 9.0, 1.2),
        (0.2, 10.0, 0.5),
        (5.0, 12.0, 1.5),
        (-6.0, 15.0, 1.0),
        (2.0, 18.0, 1.8),
    ]
    .iter()
    .map(|&(x, z, r)| Prim::sphere(dvec3(x, h(x, z), z), r))
    .collect();
    let eye = dvec3(0.0, h(0.0, -6.0) + 4.0, -6.0);
    Def {
        fov_deg: 50.0,
        near: 0.1,
        far: 1000.0,
        eye,
        target: dvec3(0.0, eye.y - 5.0, 12.0),
        radius: 1.0,
        geometry: g(vec![one(Prim::Height(Box::new(hf), 0.02)), Object::group(rocks)]),
    }
}

fn corner_near() -> Def {
    Def {
        fov_deg: 60.0,
        near: 0.05,
        far: 100.0,
        eye: dvec3(0.55, 0.5, 0.6),
        target: dvec3(0.0, 0.1, 0.0),
        radius: 0.5,
        geometry: g(vec![
            one(Prim::quad(dvec3(1.5, 0.0, 1.5), dvec3(1.5, 0.0, 0.0), dvec3(0.0, 0.0, 1.5))),
            one(Prim::quad(dvec3(0.0, 1.25, 1.5), dvec3(0.0, 1.25, 0.0), dvec3(0.0, 0.0, 1.5))),
            one(Prim::quad(dvec3(1.5, 1.25, 0.0), dvec3(1.5, 0.0, 0.0), dvec3(0.0, 1.25, 0.0))),
            one(Prim::aabb(dvec3(0.0, 0.0, 0.0), dvec3(0.12, 0.12, 0.12))),
        ]),
    }
}

fn half_sky() -> Def {
    Def {
        fov_deg: 45.0,
        near: 0.1,
        far: 100.0,
        eye: dvec3(0.0, 1.5, 0.0),
        target: dvec3(0.0, 1.5, 10.0),
        radius: 0.8,
        geometry: g(vec![
            one(Prim::quad(dvec3(0.0, 0.0, 17.5), dvec3(30.0, 0.0, 0.0), dvec3(0.0, 0.0, 22.5))),
            one(Prim::aabb(dvec3(-2.5, 0.0, 5.0), dvec3(-1.0, 1.2, 6.5))),
            one(Prim::box_yaw(dvec3(1.8, 0.5, 7.0), [0.6, 0.5, 0.6], 0.6)),
            one(Prim::sphere(dvec3(0.2, 0.6, 9.0), 0.6)),
            one(Prim::sphere(dvec3(3.5, 0.35, 4.5), 0.35)),
            one(Prim::pole(dvec3(-0.5, 0.0, 4.0), 1.3, 0.05)),
        ]),
    }
}
