//! Ray–primitive intersection in f64: planes, quads, oriented boxes, spheres, capped cylinders,
//! a procedural heightfield and triangle meshes ([`super::mesh`]), grouped into bounded objects.
//!
//! Every `hit` returns the nearest `t` in (0, tmax) along `o + t·d` with the surface's
//! *geometric* normal pointing out of the solid (or along the plane's stored normal for the
//! two-sided planes and quads); callers flip it to face the ray where they need to.

use super::mesh::Mesh;
use glam::{dvec3, DVec3};
use std::sync::Arc;

/// A rigid transform (rotation rows + translation): `apply(p) = R·(p − origin)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    pub rows: [DVec3; 3],
    pub origin: DVec3,
}

impl Rigid {
    pub const IDENTITY: Rigid = Rigid {
        rows: [dvec3(1.0, 0.0, 0.0), dvec3(0.0, 1.0, 0.0), dvec3(0.0, 0.0, 1.0)],
        origin: dvec3(0.0, 0.0, 0.0),
    };

    /// World → view for an eye at `eye` looking at `target` with world up +y: view x right,
    /// y up, z forward (the library's view space).
    pub fn look_at(eye: DVec3, target: DVec3) -> Rigid {
        let f = (target - eye).normalize();
        let r = dvec3(0.0, 1.0, 0.0).cross(f).normalize();
        let u = f.cross(r);
        Rigid {
            rows: [r, u, f],
            origin: eye,
        }
    }
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.vector(p - self.origin)
    }
    pub fn vector(&self, v: DVec3) -> DVec3 {
        dvec3(self.rows[0].dot(v), self.rows[1].dot(v), self.rows[2].dot(v))
    }
    /// The inverse rotation of a vector (Rᵀ·v).
    pub fn unvector(&self, v: DVec3) -> DVec3 {
        self.rows[0] * v.x + self.rows[1] * v.y + self.rows[2] * v.z
    }
    /// `self` applied after the inverse of `m`: the map from `m`'s target space into the
    /// space `self` maps into (for a frame that `m` moves along with its primitive).
    pub fn after_inverse_of(&self, m: &Rigid) -> Rigid {
        Rigid {
            rows: [m.vector(self.rows[0]), m.vector(self.rows[1]), m.vector(self.rows[2])],
            origin: m.point(self.origin),
        }
    }
}

/// A surface hit: distance along the ray and the outward geometric unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f64,
    pub n: DVec3,
}

/// A procedural heightfield `y = h(x, z)` over a rectangle of its own frame (solid below):
/// a sum of sines `a·sin(kx·x + kz·z + φ)` plus V-creased ridges `a·|sin(…)|`.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    /// Frame: origin and unit axes (x, up, z) of the heightfield's space, in the space it lives in.
    pub origin: DVec3,
    pub axes: [DVec3; 3],
    pub x_range: [f64; 2],
    pub z_range: [f64; 2],
    /// Smooth terms (a, kx, kz, phase).
    pub waves: Vec<[f64; 4]>,
    /// Creased terms a·|sin(kx·x + kz·z + phase)|.
    pub creases: Vec<[f64; 4]>,
    /// Base height added to every term.
    pub base: f64,
}

impl Heightfield {
    /// Height and gradient (h, ∂h/∂x, ∂h/∂z) in the heightfield's own coordinates.
    pub fn height(&self, x: f64, z: f64) -> (f64, f64, f64) {
        let (mut h, mut hx, mut hz) = (self.base, 0.0, 0.0);
        for w in &self.waves {
            let (s, c) = (w[1] * x + w[2] * z + w[3]).sin_cos();
            h += w[0] * s;
            hx += w[0] * w[1] * c;
            hz += w[0] * w[2] * c;
        }
        for w in &self.creases {
            let (s, c) = (w[1] * x + w[2] * z + w[3]).sin_cos();
            let sg = if s < 0.0 { -1.0 } else { 1.0 };
            h += w[0] * s * sg;
            hx += w[0] * w[1] * c * sg;
            hz += w[0] * w[2] * c * sg;
        }
        (h, hx, hz)
    }
    /// Height alone (the ray march's inner loop).
    pub fn height_only(&self, x: f64, z: f64) -> f64 {
        let mut h = self.base;
        for w in &self.waves {
            h += w[0] * (w[1] * x + w[2] * z + w[3]).sin();
        }
        for w in &self.creases {
            h += w[0] * (w[1] * x + w[2] * z + w[3]).sin().abs();
        }
        h
    }
    /// Bounds of h over the plane.
    fn range(&self) -> (f64, f64) {
        let amp: f64 = self.waves.iter().map(|w| w[0].abs()).sum();
        let camp: f64 = self.creases.iter().map(|w| w[0].abs()).sum();
        (self.base - amp, self.base + amp + camp)
    }
    /// Normal (outward, up) at local (x, z), in the heightfield's parent space.
    fn normal_at(&self, x: f64, z: f64) -> DVec3 {
        let (_, hx, hz) = self.height(x, z);
        let n = dvec3(-hx, 1.0, -hz).normalize();
        self.axes[0] * n.x + self.axes[1] * n.y + self.axes[2] * n.z
    }

    /// Ray-march with steps `max(f / K, floor)` (f = height above the surface, K this ray's bound
    /// on how fast f can fall, so a step of f/K can never cross the surface; K ≤ 0 is a miss),
    /// then Illinois regula falsi on the bracketing step. `floor` = `step_floor · (1 + t)` bounds the cost at
    /// grazing angles; a crossing thinner than the floor step can be missed.
    fn hit(&self, o: DVec3, d: DVec3, tmax: f64, step_floor: f64) -> Option<Hit> {
        let lo = [
            self.axes[0].dot(o - self.origin),
            self.axes[1].dot(o - self.origin),
            self.axes[2].dot(o - self.origin),
        ];
        let ld = [self.axes[0].dot(d), self.axes[1].dot(d), self.axes[2].dot(d)];
        let (ymin, ymax) = self.range();
        // f(t) = y(t) − h(x(t), z(t)) falls at most at rate k along this ray:
        // f′ = d_y − Σ a·(kx·d_x + kz·d_z)·cos(…) ≥ d_y − Σ |a|·|kx·d_x + kz·d_z| = −k.
        let k = self
            .waves
            .iter()
            .chain(&self.creases)
            .map(|w| w[0].abs() * (w[1] * ld[0] + w[2] * ld[2]).abs())
            .sum::<f64>()
            - ld[1];
        let (mut ta, mut tb) = (0.0f64, tmax);
        let ranges = [self.x_range, [ymin, ymax], self.z_range];
        for a in 0..3 {
            if ld[a] == 0.0 {
                if lo[a] < ranges[a][0] || lo[a] > ranges[a][1] {
                    return None;
                }
                continue;
            }
            let (mut t0, mut t1) = ((ranges[a][0] - lo[a]) / ld[a], (ranges[a][1] - lo[a]) / ld[a]);
            if t0 > t1 {
                std::mem::swap(&mut t0, &mut t1);
            }
            ta = ta.max(t0);
            tb = tb.min(t1);
        }
        if ta >= tb {
            return None;
        }
        let f = |t: f64| {
            let (x, z) = (lo[0] + t * ld[0], lo[2] + t * ld[2]);
            lo[1] + t * ld[1] - self.height_only(x, z)
        };
        let mut t = ta;
        let mut ft = f(t);
        if ft <= 0.0 {
            // Entered through a side of the bounding slab below the surface (patch edges only).
            return if ta > 0.0 {
                Some(Hit {
                    t: ta,
                    n: self.normal_at(lo[0] + ta * ld[0], lo[2] + ta * ld[2]),
                })
            } else {
                None
            };
        }
        if k <= 0.0 {
            // f never decreases: the ray cannot reach the surface.
            return None;
        }
        for _ in 0..1_000_000 {
            // No crossing possible in what is left of the ray: done.
            if ft > k * (tb - t) {
                return None;
            }
            let tn = (t + (ft / k).max(step_floor * (1.0 + t))).min(tb);
            let fnext = f(tn);
            if fnext <= 0.0 {
                // Illinois (regula falsi with the stale end's value halved): brackets like
                // bisection, converges superlinearly.
                let (mut a, mut fa, mut b, mut fb) = (t, ft, tn, fnext);
                let mut side = 0;
                for _ in 0..100 {
                    if b - a <= 1e-11 * (1.0 + b) || fb == 0.0 {
                        break;
                    }
                    let c = (b - fb * (b - a) / (fb - fa)).clamp(a, b);
                    let fc = f(c);
                    if fc > 0.0 {
                        (a, fa) = (c, fc);
                        if side == 1 {
                            fb *= 0.5;
                        }
                        side = 1;
                    } else {
                        (b, fb) = (c, fc);
                        if side == -1 {
                            fa *= 0.5;
                        }
                        side = -1;
                    }
                }
                // The first point at or below the surface.
                let th = b;
                return Some(Hit {
                    t: th,
                    n: self.normal_at(lo[0] + th * ld[0], lo[2] + th * ld[2]),
                });
            }
            if tn >= tb {
                return None;
            }
            t = tn;
            ft = fnext;
        }
        None
    }
}

/// One analytic primitive.
#[derive(Clone, Debug, PartialEq)]
pub enum Prim {
    /// Infinite two-sided plane through `p` with normal `n`.
    Plane {
        p: DVec3,
        n: DVec3,
    },
    /// Two-sided rectangle `c + a·u + b·v`, |a|, |b| ≤ 1 (u ⟂ v).
    Quad {
        c: DVec3,
        u: DVec3,
        v: DVec3,
    },
    /// Oriented box: centre, unit axes, half extents.
    Box {
        c: DVec3,
        axes: [DVec3; 3],
        half: [f64; 3],
    },
    Sphere {
        c: DVec3,
        r: f64,
    },
    /// Capped cylinder: centre, unit axes (the second is the cylinder's axis), half length, radius.
    Cylinder {
        c: DVec3,
        axes: [DVec3; 3],
        half_len: f64,
        r: f64,
    },
    /// A heightfield (boxed: it is large) and its step floor (see [`Heightfield::hit`]).
    Height(Box<Heightfield>, f64),
    /// A triangle mesh with its BVH (shared: it is built once), in the space that `local`
    /// maps this primitive's space into: transforming the primitive composes `local` and
    /// leaves the mesh and its tree as they are.
    Mesh(Arc<Mesh>, Rigid),
}

const X: DVec3 = dvec3(1.0, 0.0, 0.0);
const Y: DVec3 = dvec3(0.0, 1.0, 0.0);
const Z: DVec3 = dvec3(0.0, 0.0, 1.0);

impl Prim {
    pub fn plane(p: DVec3, n: DVec3) -> Prim {
        Prim::Plane { p, n: n.normalize() }
    }
    pub fn quad(c: DVec3, u: DVec3, v: DVec3) -> Prim {
        assert!(
            u.dot(v).abs() < 1e-9 * u.length() * v.length(),
            "quad edges must be orthogonal"
        );
        Prim::Quad { c, u, v }
    }
    /// Axis-aligned box from its corners.
    pub fn aabb(lo: DVec3, hi: DVec3) -> Prim {
        let c = (lo + hi) * 0.5;
        let h = (hi - lo) * 0.5;
        Prim::Box {
            c,
            axes: [X, Y, Z],
            half: [h.x, h.y, h.z],
        }
    }
    /// Box rotated by `yaw` radians about the vertical axis through its centre.
    pub fn box_yaw(c: DVec3, half: [f64; 3], yaw: f64) -> Prim {
        let (s, co) = yaw.sin_cos();
        Prim::Box {
            c,
            axes: [dvec3(co, 0.0, -s), Y, dvec3(s, 0.0, co)],
            half,
        }
    }
    pub fn sphere(c: DVec3, r: f64) -> Prim {
        Prim::Sphere { c, r }
    }
    /// Vertical capped cylinder from `base` up `height`.
    pub fn pole(base: DVec3, height: f64, r: f64) -> Prim {
        Prim::Cylinder {
            c: base + Y * (0.5 * height),
            axes: [X, Y, Z],
            half_len: 0.5 * height,
            r,
        }
    }
    /// Capped cylinder between two points.
    pub fn cylinder(a: DVec3, b: DVec3, r: f64) -> Prim {
        let ax = (b - a).normalize();
        let helper = if ax.x.abs() < 0.9 { X } else { Y };
        let e0 = helper.cross(ax).normalize();
        let e2 = ax.cross(e0);
        Prim::Cylinder {
            c: (a + b) * 0.5,
            axes: [e0, ax, e2],
            half_len: 0.5 * (b - a).length(),
            r,
        }
    }

    /// The same primitive after the rigid transform `m`.
    pub fn transformed(&self, m: &Rigid) -> Prim {
        let ax = |a: &[DVec3; 3]| [m.vector(a[0]), m.vector(a[1]), m.vector(a[2])];
        match self {
            Prim::Plane { p, n } => Prim::Plane {
                p: m.point(*p),
                n: m.vector(*n),
            },
            Prim::Quad { c, u, v } => Prim::Quad {
                c: m.point(*c),
                u: m.vector(*u),
                v: m.vector(*v),
            },
            Prim::Box { c, axes, half } => Prim::Box {
                c: m.point(*c),
                axes: ax(axes),
                half: *half,
            },
            Prim::Sphere { c, r } => Prim::Sphere { c: m.point(*c), r: *r },
            Prim::Cylinder { c, axes, half_len, r } => Prim::Cylinder {
                c: m.point(*c),
                axes: ax(axes),
                half_len: *half_len,
                r: *r,
            },
            Prim::Height(h, floor) => {
                let mut h2 = (**h).clone();
                h2.origin = m.point(h.origin);
                h2.axes = ax(&h.axes);
                Prim::Height(Box::new(h2), *floor)
            }
            Prim::Mesh(mesh, local) => Prim::Mesh(mesh.clone(), local.after_inverse_of(m)),
        }
    }

    /// Axis-aligned bounds, None for unbounded primitives.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let from_axes = |c: DVec3, axes: &[DVec3; 3], half: [f64; 3]| {
            let e = dvec3(
                axes[0].x.abs() * half[0] + axes[1].x.abs() * half[1] + axes[2].x.abs() * half[2],
                axes[0].y.abs() * half[0] + axes[1].y.abs() * half[1] + axes[2].y.abs() * half[2],
                axes[0].z.abs() * half[0] + axes[1].z.abs() * half[1] + axes[2].z.abs() * half[2],
            );
            Some((c - e, c + e))
        };
        match self {
            // The mesh's tree bounds it; an object box around it would only repeat that test.
            Prim::Plane { .. } | Prim::Height(..) | Prim::Mesh(..) => None,
            Prim::Quad { c, u, v } => {
                let e = dvec3(u.x.abs() + v.x.abs(), u.y.abs() + v.y.abs(), u.z.abs() + v.z.abs());
                Some((*c - e, *c + e))
            }
            Prim::Box { c, axes, half } => from_axes(*c, axes, *half),
            Prim::Sphere { c, r } => Some((*c - dvec3(*r, *r, *r), *c + dvec3(*r, *r, *r))),
            Prim::Cylinder { c, axes, half_len, r } => from_axes(*c, axes, [*r, *half_len, *r]),
        }
    }

    /// Nearest hit in (0, tmax).
    pub fn hit(&self, o: DVec3, d: DVec3, tmax: f64) -> Option<Hit> {
        match self {
            Prim::Plane { p, n } => {
                let den = n.dot(d);
                if den == 0.0 {
                    return None;
                }
                let t = n.dot(*p - o) / den;
                (t > 0.0 && t < tmax).then_some(Hit { t, n: *n })
            }
            Prim::Quad { c, u, v } => {
                let n = u.cross(*v).normalize();
                let den = n.dot(d);
                if den == 0.0 {
                    return None;
                }
                let t = n.dot(*c - o) / den;
                if !(t > 0.0 && t < tmax) {
                    return None;
                }
                let q = o + d * t - *c;
                let (a, b) = (q.dot(*u) / u.dot(*u), q.dot(*v) / v.dot(*v));
                (a.abs() <= 1.0 && b.abs() <= 1.0).then_some(Hit { t, n })
            }
            Prim::Box { c, axes, half } => {
                let oc = o - *c;
                let (mut t_in, mut t_out) = (f64::NEG_INFINITY, f64::INFINITY);
                let (mut n_in, mut n_out) = (DVec3::ZERO, DVec3::ZERO);
                for a in 0..3 {
                    let (lo, ld) = (axes[a].dot(oc), axes[a].dot(d));
                    if ld == 0.0 {
                        if lo.abs() > half[a] {
                            return None;
                        }
                        continue;
                    }
                    let s = if ld > 0.0 { 1.0 } else { -1.0 };
                    // Entry through the face facing the ray, exit through the opposite one.
                    let t0 = (-s * half[a] - lo) / ld;
                    let t1 = (s * half[a] - lo) / ld;
                    if t0 > t_in {
                        t_in = t0;
                        n_in = axes[a] * -s;
                    }
                    if t1 < t_out {
                        t_out = t1;
                        n_out = axes[a] * s;
                    }
                }
                if t_in > t_out {
                    return None;
                }
                if t_in > 0.0 {
                    (t_in < tmax).then_some(Hit { t: t_in, n: n_in })
                } else {
                    (t_out > 0.0 && t_out < tmax).then_some(Hit { t: t_out, n: n_out })
                }
            }
            Prim::Sphere { c, r } => {
                let oc = o - *c;
                let a = d.dot(d);
                let b = oc.dot(d);
                let disc = b * b - a * (oc.dot(oc) - r * r);
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                let mut t = (-b - sq) / a;
                if t <= 0.0 {
                    t = (-b + sq) / a;
                }
                (t > 0.0 && t < tmax).then(|| Hit {
                    t,
                    n: (oc + d * t) * (1.0 / r),
                })
            }
            Prim::Cylinder { c, axes, half_len, r } => {
                let oc = o - *c;
                let lo = [axes[0].dot(oc), axes[1].dot(oc), axes[2].dot(oc)];
                let ld = [axes[0].dot(d), axes[1].dot(d), axes[2].dot(d)];
                let mut best: Option<Hit> = None;
                let mut take = |t: f64, n: DVec3| {
                    if t > 0.0 && t < tmax && best.map_or(true, |b| t < b.t) {
                        best = Some(Hit { t, n });
                    }
                };
                let a = ld[0] * ld[0] + ld[2] * ld[2];
                if a > 0.0 {
                    let b = lo[0] * ld[0] + lo[2] * ld[2];
                    let disc = b * b - a * (lo[0] * lo[0] + lo[2] * lo[2] - r * r);
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        for t in [(-b - sq) / a, (-b + sq) / a] {
                            let y = lo[1] + t * ld[1];
                            if y.abs() <= *half_len {
                                let (x, z) = (lo[0] + t * ld[0], lo[2] + t * ld[2]);
                                take(t, (axes[0] * x + axes[2] * z) * (1.0 / r));
                            }
                        }
                    }
                }
                if ld[1] != 0.0 {
                    for s in [-1.0, 1.0] {
                        let t = (s * half_len - lo[1]) / ld[1];
                        let (x, z) = (lo[0] + t * ld[0], lo[2] + t * ld[2]);
                        if x * x + z * z <= r * r {
                            take(t, axes[1] * s);
                        }
                    }
                }
                best
            }
            Prim::Height(h, floor) => h.hit(o, d, tmax, *floor),
            Prim::Mesh(mesh, local) => mesh.hit(local.point(o), local.vector(d), tmax).map(|h| Hit {
                t: h.t,
                n: local.unvector(h.n),
            }),
        }
    }
}

/// Primitives tested together behind one bounding box (None: always tested).
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub bounds: Option<(DVec3, DVec3)>,
    pub prims: Vec<Prim>,
}

impl Object {
    /// A group bounded by the union of its members' bounds (unbounded if any member is).
    pub fn group(prims: Vec<Prim>) -> Object {
        let mut b: Option<(DVec3, DVec3)> = None;
        for p in &prims {
            let Some((lo, hi)) = p.bounds() else {
                return Object { bounds: None, prims };
            };
            b = Some(match b {
                None => (lo, hi),
                Some((l, h)) => (l.min(lo), h.max(hi)),
            });
        }
        Object {
            bounds: if prims.len() > 1 { b } else { None },
            prims,
        }
    }
}

/// Does the ray enter the box before `tmax`?
fn slab(o: DVec3, inv_d: DVec3, lo: DVec3, hi: DVec3, tmax: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, tmax);
    for a in 0..3 {
        let (ta, tb) = (
            (lo[a] - o[a]) * inv_d[a],
            (hi[a] - o[a]) * inv_d[a],
        );
        if ta.is_nan() || tb.is_nan() {
            // 0·∞: the ray lies in a face's plane, parallel to the axis; the other axes decide.
            continue;
        }
        let (ta, tb) = if ta < tb { (ta, tb) } else { (tb, ta) };
        t0 = t0.max(ta);
        t1 = t1.min(tb);
    }
    t0 <= t1
}

/// A scene's geometry in one space (view space for the shipped scenes).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Geometry {
    pub objects: Vec<Object>,
}

impl Geometry {
    pub fn new(objects: Vec<Object>) -> Geometry {
        Geometry { objects }
    }
    /// Every primitive its own object.
    pub fn from_prims(prims: Vec<Prim>) -> Geometry {
        Geometry {
            objects: prims
                .into_iter()
                .map(|p| Object {
                    bounds: None,
                    prims: vec![p],
                })
                .collect(),
        }
    }
    pub fn transformed(&self, m: &Rigid) -> Geometry {
        Geometry {
            objects: self
                .objects
                .iter()
                .map(|o| Object::group(o.prims.iter().map(|p| p.transformed(m)).collect()))
                .collect(),
        }
    }
    /// Nearest hit in (0, tmax) over every object.
    pub fn hit(&self, o: DVec3, d: DVec3, tmax: f64) -> Option<Hit> {
        let inv = dvec3(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut best: Option<Hit> = None;
        let mut tm = tmax;
        for obj in &self.objects {
            if let Some((lo, hi)) = obj.bounds {
                if !slab(o, inv, lo, hi, tm) {
                    continue;
                }
            }
            for p in &obj.prims {
                if let Some(h) = p.hit(o, d, tm) {
                    tm = h.t;
                    best = Some(h);
                }
            }
        }
        best
    }
}
