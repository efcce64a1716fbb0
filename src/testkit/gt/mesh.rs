//! Triangle meshes for the ground truth: f64 triangles behind a bounding volume hierarchy
//! (binned surface-area heuristic), built once when the mesh is made, and [`MeshBuilder`], the
//! tessellators the procedural scenes are made of (parametric grids, boxes, cylinders, spheres,
//! OBJ text).
//!
//! Triangles are two-sided; a hit's normal is the triangle's geometric normal (counter-clockwise
//! winding), which callers flip to face the ray as they do for every primitive.

use super::geom::Hit;
use glam::{dvec3, DVec3};
use std::fmt;

/// One triangle prepared for Möller–Trumbore: a corner, the two edges from it, the unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tri {
    v0: DVec3,
    e1: DVec3,
    e2: DVec3,
    n: DVec3,
}

impl Tri {
    /// Nearest hit in (0, tmax); the barycentric tests are inclusive so that a ray through a
    /// shared edge finds at least one of the two triangles.
    #[inline]
    fn hit(&self, o: DVec3, d: DVec3, tmax: f64) -> Option<f64> {
        let p = d.cross(self.e2);
        let det = self.e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - self.v0;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = d.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(q) * inv;
        (t > 0.0 && t < tmax).then_some(t)
    }
}

/// A BVH node: its box, and either a leaf's range of triangles (`count` > 0) or, for an inner
/// node (`count` = 0), the index of its first child (the second follows it).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    start: u32,
    count: u32,
}

/// Deepest tree the traversal's fixed stack can walk (the build checks it).
const MAX_DEPTH: usize = 96;
/// Leaves never hold more than this many triangles (the SAH may stop sooner).
const MAX_LEAF: usize = 8;
const BINS: usize = 16;
/// SAH cost of one node visit relative to one triangle test.
const TRAVERSAL_COST: f64 = 1.0;

/// An indexed triangle mesh and its BVH.
#[derive(Clone, PartialEq)]
pub struct Mesh {
    /// The vertices and triangles as given (degenerate triangles included).
    pub vertices: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Non-degenerate triangles in leaf order.
    tris: Vec<Tri>,
    nodes: Vec<Node>,
}

impl fmt::Debug for Mesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Mesh {{ {} vertices, {} triangles, {} BVH nodes }}",
            self.vertices.len(),
            self.triangles.len(),
            self.nodes.len()
        )
    }
}

fn area(lo: DVec3, hi: DVec3) -> f64 {
    let e = (hi - lo).max(DVec3::ZERO);
    2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
}

/// Entry distance of the ray into the box if it enters before `tmax`.
#[inline]
fn enter(n: &Node, o: DVec3, inv: DVec3, tmax: f64) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, tmax);
    for a in 0..3 {
        let ta = (n.lo[a] - o[a]) * inv[a];
        let tb = (n.hi[a] - o[a]) * inv[a];
        // 0·∞ = NaN when the ray lies in a slab's boundary plane: f64::min / max drop it, and
        // the other bound decides (a ray exactly in a box face may miss that box, a case of
        // measure zero that no AO estimate can see).
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    }
    (t0 <= t1).then_some(t0)
}

impl Mesh {
    /// The mesh with its BVH. Triangles of zero area (or with non-finite corners) are kept in
    /// `triangles` but never hit. Panics if an index is out of range.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        let mut tris = Vec::with_capacity(triangles.len());
        for t in &triangles {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let n = e1.cross(e2);
            let len = n.length();
            if len > 0.0 && len.is_finite() {
                tris.push(Tri { v0: a, e1, e2, n: n / len });
            }
        }
        let mut m = Mesh { vertices, triangles, tris, nodes: Vec::new() };
        m.build(MAX_LEAF);
        m
    }

    /// The same triangles in one leaf: every ray tests every triangle (the brute-force
    /// reference the BVH is checked against).
    pub fn brute_force(&self) -> Mesh {
        let mut m = self.clone();
        m.build(usize::MAX);
        m
    }

    /// Triangles that can be hit (non-degenerate).
    pub fn live_triangles(&self) -> usize {
        self.tris.len()
    }

    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        (!self.tris.is_empty()).then(|| (self.nodes[0].lo, self.nodes[0].hi))
    }

    /// Builds the tree over `self.tris` (reordering them); `max_leaf` = usize::MAX gives one leaf.
    fn build(&mut self, max_leaf: usize) {
        let n = self.tris.len();
        let bound = |t: &Tri| {
            let (b, c) = (t.v0 + t.e1, t.v0 + t.e2);
            (t.v0.min(b).min(c), t.v0.max(b).max(c))
        };
        let boxes: Vec<(DVec3, DVec3)> = self.tris.iter().map(bound).collect();
        let cent: Vec<DVec3> = boxes.iter().map(|(l, h)| (*l + *h) * 0.5).collect();
        let mut idx: Vec<u32> = (0..n as u32).collect();
        let mut nodes = vec![Node { lo: DVec3::ZERO, hi: DVec3::ZERO, start: 0, count: 0 }];
        // (node, begin, end, depth)
        let mut work = vec![(0usize, 0usize, n, 1usize)];
        while let Some((ni, b, e, depth)) = work.pop() {
            assert!(depth <= MAX_DEPTH, "BVH deeper than {MAX_DEPTH}");
            let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &i in &idx[b..e] {
                let (l, h) = boxes[i as usize];
                lo = lo.min(l);
                hi = hi.max(h);
                clo = clo.min(cent[i as usize]);
                chi = chi.max(cent[i as usize]);
            }
            let count = e - b;
            let leaf = Node { lo, hi, start: b as u32, count: count as u32 };
            if count <= 2 || max_leaf == usize::MAX {
                nodes[ni] = leaf;
                continue;
            }
            // Binned SAH over the three axes: (cost, axis, last bin of the left side).
            let mut best: Option<(f64, usize, usize)> = None;
            for a in 0..3 {
                let ext = chi[a] - clo[a];
                if ext <= 0.0 {
                    continue;
                }
                let scale = BINS as f64 / ext;
                let mut bins = [(0usize, DVec3::INFINITY, DVec3::NEG_INFINITY); BINS];
                for &i in &idx[b..e] {
                    let k = (((cent[i as usize][a] - clo[a]) * scale) as usize).min(BINS - 1);
                    let (l, h) = boxes[i as usize];
                    bins[k].0 += 1;
                    bins[k].1 = bins[k].1.min(l);
                    bins[k].2 = bins[k].2.max(h);
                }
                let mut right = [0.0f64; BINS];
                let (mut rc, mut rl, mut rh) = (0usize, DVec3::INFINITY, DVec3::NEG_INFINITY);
                for k in (1..BINS).rev() {
                    rc += bins[k].0;
                    rl = rl.min(bins[k].1);
                    rh = rh.max(bins[k].2);
                    right[k] = if rc > 0 { rc as f64 * area(rl, rh) } else { 0.0 };
                }
                let (mut lc, mut ll, mut lh) = (0usize, DVec3::INFINITY, DVec3::NEG_INFINITY);
                for k in 0..BINS - 1 {
                    lc += bins[k].0;
                    ll = ll.min(bins[k].1);
                    lh = lh.max(bins[k].2);
                    if lc == 0 || lc == count {
                        continue;
                    }
                    let cost = lc as f64 * area(ll, lh) + right[k + 1];
                    if best.map_or(true, |(c, _, _)| cost < c) {
                        best = Some((cost, a, k));
                    }
                }
            }
            let parent_area = area(lo, hi).max(f64::MIN_POSITIVE);
            let split = match best {
                Some((cost, a, k)) => {
                    let sah = TRAVERSAL_COST + cost / parent_area;
                    if sah >= count as f64 && count <= max_leaf {
                        None
                    } else {
                        let scale = BINS as f64 / (chi[a] - clo[a]);
                        let (l, r): (Vec<u32>, Vec<u32>) = idx[b..e].iter().partition(|&&i| {
                            (((cent[i as usize][a] - clo[a]) * scale) as usize).min(BINS - 1) <= k
                        });
                        let m = b + l.len();
                        idx[b..m].copy_from_slice(&l);
                        idx[m..e].copy_from_slice(&r);
                        Some(m)
                    }
                }
                // Every centroid in one point: split the list in half if it is too long.
                None if count > max_leaf => Some(b + count / 2),
                None => None,
            };
            match split {
                None => nodes[ni] = leaf,
                Some(m) => {
                    let c = nodes.len();
                    nodes.push(leaf);
                    nodes.push(leaf);
                    nodes[ni] = Node { lo, hi, start: c as u32, count: 0 };
                    work.push((c, b, m, depth + 1));
                    work.push((c + 1, m, e, depth + 1));
                }
            }
        }
        self.tris = idx.iter().map(|&i| self.tris[i as usize]).collect();
        self.nodes = nodes;
    }

    /// Nearest hit in (0, tmax) along `o + t·d`, with the triangle's unit normal.
    pub fn hit(&self, o: DVec3, d: DVec3, tmax: f64) -> Option<Hit> {
        if self.tris.is_empty() {
            return None;
        }
        let inv = dvec3(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut tm = tmax;
        let mut best: Option<usize> = None;
        let mut stack = [0u32; MAX_DEPTH + 1];
        let mut sp = 0usize;
        enter(&self.nodes[0], o, inv, tm)?;
        let mut ni = 0usize;
        loop {
            let node = &self.nodes[ni];
            if node.count > 0 {
                let s = node.start as usize;
                for (k, t) in self.tris[s..s + node.count as usize].iter().enumerate() {
                    if let Some(th) = t.hit(o, d, tm) {
                        tm = th;
                        best = Some(s + k);
                    }
                }
            } else {
                let c = node.start as usize;
                let ea = enter(&self.nodes[c], o, inv, tm);
                let eb = enter(&self.nodes[c + 1], o, inv, tm);
                match (ea, eb) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (c, c + 1) } else { (c + 1, c) };
                        stack[sp] = far as u32;
                        sp += 1;
                        ni = near;
                        continue;
                    }
                    (Some(_), None) => {
                        ni = c;
                        continue;
                    }
                    (None, Some(_)) => {
                        ni = c + 1;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next subtree that the ray still reaches before the nearest hit so far.
            loop {
                if sp == 0 {
                    return best.map(|i| Hit { t: tm, n: self.tris[i].n });
                }
                sp -= 1;
                let cand = stack[sp] as usize;
                if enter(&self.nodes[cand], o, inv, tm).is_some() {
                    ni = cand;
                    break;
                }
            }
        }
    }
}

/// Collects triangles; every shape is appended with outward (counter-clockwise seen from
/// outside) winding where it has an outside.
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    pub vertices: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl MeshBuilder {
    pub fn new() -> MeshBuilder {
        MeshBuilder::default()
    }
    pub fn finish(self) -> Mesh {
        Mesh::new(self.vertices, self.triangles)
    }
    pub fn vertex(&mut self, p: DVec3) -> u32 {
        self.vertices.push(p);
        (self.vertices.len() - 1) as u32
    }
    pub fn tri(&mut self, a: DVec3, b: DVec3, c: DVec3) {
        let i = self.vertex(a);
        self.vertex(b);
        self.vertex(c);
        self.triangles.push([i, i + 1, i + 2]);
    }
    /// The quad a b c d (in order around it) as two triangles.
    pub fn quad(&mut self, a: DVec3, b: DVec3, c: DVec3, d: DVec3) {
        let i = self.vertex(a);
        for p in [b, c, d] {
            self.vertex(p);
        }
        self.triangles.push([i, i + 1, i + 2]);
        self.triangles.push([i, i + 2, i + 3]);
    }
    /// A parametric surface `f(u, v)`, u, v ∈ [0, 1], on an `nu` × `nv` grid of quads, each
    /// split along the diagonal that keeps it closer to flat. Counter-clockwise seen from
    /// the side ∂f/∂u × ∂f/∂v points to.
    pub fn grid(&mut self, nu: usize, nv: usize, f: impl Fn(f64, f64) -> DVec3) {
        let base = self.vertices.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                self.vertices.push(f(i as f64 / nu as f64, j as f64 / nv as f64));
            }
        }
        let at = |i: usize, j: usize| base + (j * (nu + 1) + i) as u32;
        for j in 0..nv {
            for i in 0..nu {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                let p = |k: u32| self.vertices[k as usize];
                if (p(a) - p(c)).length_squared() <= (p(b) - p(d)).length_squared() {
                    self.triangles.push([a, b, c]);
                    self.triangles.push([a, c, d]);
                } else {
                    self.triangles.push([a, b, d]);
                    self.triangles.push([b, c, d]);
                }
            }
        }
    }
    /// An oriented box: centre, unit axes (right-handed), half extents; outward faces
    /// (`inward` flips them: the inside of a room).
    pub fn cuboid(&mut self, c: DVec3, axes: [DVec3; 3], half: [f64; 3], inward: bool) {
        let e = [axes[0] * half[0], axes[1] * half[1], axes[2] * half[2]];
        for a in 0..3 {
            let (u, v) = (e[(a + 1) % 3], e[(a + 2) % 3]);
            for s in [1.0, -1.0] {
                let fc = c + e[a] * s;
                // u × v = +e[a] direction: counter-clockwise seen from +e[a].
                let (u, v) = if (s > 0.0) != inward { (u, v) } else { (v, u) };
                self.quad(fc - u - v, fc + u - v, fc + u + v, fc - u + v);
            }
        }
    }
    /// Axis-aligned box from its corners.
    pub fn aabb(&mut self, lo: DVec3, hi: DVec3) {
        let h = (hi - lo) * 0.5;
        self.cuboid((lo + hi) * 0.5, [DVec3::X, DVec3::Y, DVec3::Z], [h.x, h.y, h.z], false);
    }
    /// A box rotated by `yaw` about the vertical, then tilted by `tilt` about its own x axis.
    pub fn box_yaw_tilt(&mut self, c: DVec3, half: [f64; 3], yaw: f64, tilt: f64) {
        let (s, co) = yaw.sin_cos();
        let (ts, tc) = tilt.sin_cos();
        let x = dvec3(co, 0.0, -s);
        let z0 = dvec3(s, 0.0, co);
        let y = DVec3::Y * tc + z0 * ts;
        let z = x.cross(y);
        self.cuboid(c, [x, y, z], half, false);
    }
    /// A closed cylinder between `a` and `b` with `segments` sides and `rings` bands along it.
    pub fn cylinder(&mut self, a: DVec3, b: DVec3, r: f64, segments: usize, rings: usize) {
        let ax = b - a;
        let helper = if ax.normalize().x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let e0 = helper.cross(ax).normalize();
        let e1 = ax.normalize().cross(e0);
        let ring = move |u: f64| {
            let (s, c) = (std::f64::consts::TAU * u).sin_cos();
            e0 * c + e1 * s
        };
        self.grid(segments, rings, |u, v| a + ax * v + ring(u) * r);
        for (centre, flip) in [(a, true), (b, false)] {
            // A cap as a fan of triangles with an exact centre vertex.
            for i in 0..segments {
                let (p, q) = (ring(i as f64 / segments as f64), ring((i + 1) as f64 / segments as f64));
                let (p, q) = if flip { (q, p) } else { (p, q) };
                self.tri(centre, centre + p * r, centre + q * r);
            }
        }
    }
    /// A UV sphere with exact poles (no zero-area triangles off them).
    pub fn sphere(&mut self, c: DVec3, r: f64, segments: usize, rings: usize) {
        self.grid(segments, rings, |u, v| {
            let th = std::f64::consts::PI * v;
            let (st, ct) = if v == 0.0 { (0.0, 1.0) } else if v == 1.0 { (0.0, -1.0) } else { th.sin_cos() };
            let (sp, cp) = (std::f64::consts::TAU * u).sin_cos();
            // ∂u × ∂v points out.
            c + dvec3(st * cp, ct, st * sp) * r
        });
    }
    /// Vertices and faces of OBJ text (`v x y z`, `f a b c…` with 1-based or negative indices,
    /// `a/t/n` forms allowed; polygons fanned), each vertex mapped by `map`.
    pub fn obj(&mut self, text: &str, map: impl Fn(DVec3) -> DVec3) -> Result<(), String> {
        let base = self.vertices.len();
        for (ln, line) in text.lines().enumerate() {
            let mut w = line.split_whitespace();
            match w.next() {
                Some("v") => {
                    let c: Vec<f64> = w.take(3).map(|s| s.parse::<f64>()).collect::<Result<_, _>>().map_err(|e| format!("line {}: {e}", ln + 1))?;
                    if c.len() != 3 {
                        return Err(format!("line {}: a vertex needs three coordinates", ln + 1));
                    }
                    self.vertices.push(map(dvec3(c[0], c[1], c[2])));
                }
                Some("f") => {
                    let count = self.vertices.len() - base;
                    let mut ids = Vec::new();
                    for s in w {
                        let i: i64 = s.split('/').next().unwrap_or("").parse().map_err(|e| format!("line {}: {e}", ln + 1))?;
                        let k = if i < 0 { count as i64 + i } else { i - 1 };
                        if k < 0 || k >= count as i64 {
                            return Err(format!("line {}: index {i} out of range", ln + 1));
                        }
                        ids.push((base as i64 + k) as u32);
                    }
                    if ids.len() < 3 {
                        return Err(format!("line {}: a face needs three corners", ln + 1));
                    }
                    for k in 1..ids.len() - 1 {
                        self.triangles.push([ids[0], ids[k], ids[k + 1]]);
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible uniform in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn v(&mut self, s: f64) -> DVec3 {
            dvec3(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * s
        }
    }

    #[test]
    fn bvh_matches_brute_force() {
        let mut r = Lcg(7);
        let mut b = MeshBuilder::new();
        // Clustered small triangles, a few long thin ones, an axis-aligned floor and a sphere:
        // what the scenes have.
        for _ in 0..3000 {
            let c = r.v(10.0);
            b.tri(c, c + r.v(0.6), c + r.v(0.6));
        }
        for _ in 0..30 {
            let c = r.v(10.0);
            b.tri(c, c + r.v(12.0), c + r.v(0.05));
        }
        b.quad(dvec3(-6.0, -5.0, -6.0), dvec3(-6.0, -5.0, 6.0), dvec3(6.0, -5.0, 6.0), dvec3(6.0, -5.0, -6.0));
        b.sphere(dvec3(1.0, 2.0, 0.5), 1.5, 24, 12);
        let mesh = b.finish();
        let brute = mesh.brute_force();
        assert_eq!(brute.nodes.len(), 1);
        assert!(mesh.nodes.len() > 500, "{:?}", mesh);
        let (mut hits, mut rays) = (0, 0);
        for k in 0..4000 {
            let o = r.v(14.0);
            // Some rays axis-aligned (zero direction components), the rest random.
            let d = if k % 10 == 0 { [DVec3::X, DVec3::NEG_Y, DVec3::Z][k % 3] } else { r.v(1.0).normalize() };
            let tmax = if k % 2 == 0 { f64::INFINITY } else { 3.0 };
            let (a, b) = (mesh.hit(o, d, tmax), brute.hit(o, d, tmax));
            rays += 1;
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    // Bit-equal distances (two triangles tied at a shared edge may give
                    // either normal).
                    assert_eq!(a.t, b.t, "ray {k}");
                    assert!(a.t > 0.0 && a.t < tmax);
                }
                (None, None) => {}
                _ => panic!("ray {k}: BVH {a:?} vs brute force {b:?}"),
            }
        }
        assert!(hits > rays / 10 && hits < rays, "{hits} of {rays} rays hit");
    }

    #[test]
    fn triangles_and_shapes_hit_where_they_are() {
        let mut b = MeshBuilder::new();
        b.aabb(dvec3(-1.0, -1.0, -1.0), dvec3(1.0, 1.0, 1.0));
        let m = b.finish();
        // From outside along each axis: the near face at distance 2, normal facing back.
        for (o, d) in [(dvec3(-3.0, 0.1, 0.2), DVec3::X), (dvec3(0.3, 5.0, -0.2), DVec3::NEG_Y)] {
            let h = m.hit(o, d, f64::INFINITY).expect("hit");
            assert!((h.t - 2.0).abs() < 1e-12 || (h.t - 4.0).abs() < 1e-12, "{h:?}");
            assert!((h.n.dot(d).abs() - 1.0).abs() < 1e-12);
            // Outward winding: the normal of the face entered points against the ray.
            assert!(h.n.dot(d) < 0.0, "{h:?}");
        }
        assert!(m.hit(dvec3(-3.0, 0.1, 0.2), DVec3::X, 1.9).is_none());
        assert!(m.hit(dvec3(-3.0, 1.1, 0.2), DVec3::X, 10.0).is_none());
        // A sphere's outward winding and radius.
        let mut b = MeshBuilder::new();
        b.sphere(DVec3::ZERO, 1.0, 64, 32);
        let m = b.finish();
        assert_eq!(m.live_triangles(), 2 * 64 * 32 - 2 * 64, "pole triangles of zero area dropped");
        let h = m.hit(dvec3(0.0, 0.0, -5.0), DVec3::Z, f64::INFINITY).expect("sphere");
        assert!((h.t - 4.0).abs() < 2e-3 && h.n.z < -0.99, "{h:?}");
        // A cylinder cap's winding.
        let mut b = MeshBuilder::new();
        b.cylinder(DVec3::ZERO, dvec3(0.0, 2.0, 0.0), 0.5, 16, 2);
        let m = b.finish();
        let h = m.hit(dvec3(0.1, 5.0, 0.0), DVec3::NEG_Y, f64::INFINITY).expect("cap");
        assert!((h.t - 3.0).abs() < 1e-12 && h.n.y > 0.999, "{h:?}");
        let h = m.hit(dvec3(0.03, 1.3, -3.0), DVec3::Z, f64::INFINITY).expect("side");
        assert!(h.n.z < -0.95, "{h:?}");
    }

    #[test]
    fn obj_text_parses() {
        let mut b = MeshBuilder::new();
        b.obj("# c\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1 -3/2 -2/3\n", |p| p * 2.0).expect("valid");
        assert_eq!(b.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert_eq!(b.vertices[2], dvec3(2.0, 2.0, 0.0));
        assert!(MeshBuilder::new().obj("v 0 0 0\nf 1 2 3\n", |p| p).is_err());
        assert!(MeshBuilder::new().obj("v 0 0\n", |p| p).is_err());
    }
}
