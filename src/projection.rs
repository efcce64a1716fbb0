//! AO_SetProjection's core: the camera fields from an engine's projection matrix.
//!
//! The matrix is taken as it maps a column vector, `clip = P · v`, from the engine's view space
//! (left-handed +z forward or right-handed -z forward: the sign of the w row says which) to
//! clip space with z in [0, 1] (Vulkan, D3D) or, on request, in [-1, 1] (GL; the depth buffer
//! then holds `(z_ndc + 1) / 2`). Either way the depth buffer is `d = A + B / z` (perspective)
//! or `d = A·z + B` (orthographic) in the forward distance z, and near and far follow from
//! where d is 0 and 1. What the library cannot represent is refused with the reason.

use glam::{DMat4, DVec4};

/// The camera fields a projection matrix gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Perspective: the vertical field of view in radians. Orthographic: the view height.
    pub fov: f64,
    pub aspect: f64,
    pub near: f64,
    /// +infinity for an infinite far plane (perspective only).
    pub far: f64,
    pub ortho: bool,
    /// Depth 1 at the near plane, 0 at the far plane.
    pub reversed: bool,
    /// The view space looks down -z (glm, GL, most Vulkan engines).
    pub right_handed: bool,
    /// NDC +y is view-space up: Vulkan (NDC y = -1 at row 0 of a positive-height viewport)
    /// and GL (window row 0 at the bottom) put the view's bottom at row 0.
    pub rows_bottom_up: bool,
    /// Where the view axis lands in NDC (an off-centre frustum, TAA jitter), accepted within the
    /// caller's limit: m_ProjectionCenter.
    pub shift: [f64; 2],
}

/// Relative size below which a matrix entry that must be zero counts as zero (the f32 input
/// rounds at 6e-8; products of rounded terms a little above).
const ZERO: f64 = 1e-6;

/// How far past A = 1 (standard) or A = 0 (reversed) an "infinite" perspective may place its far
/// plane: tweaked infinite projections (glm's epsilon variant, 2.4e-7) land just past it.
const INFINITE_SLACK: f64 = 1e-5;

fn is_zero(v: f64, scale: f64) -> bool {
    v.abs() <= ZERO * scale
}

fn row_scale(r: DVec4) -> f64 {
    r.abs().max_element()
}

/// Decomposes `m` (the column-vector matrix); `clip_z_gl`: clip z is in [-1, 1].
/// `max_shift`: the largest frustum shift accepted per axis, in NDC units.
pub fn decompose(m: DMat4, clip_z_gl: bool, max_shift: [f64; 2]) -> Result<Projection, String> {
    if !m.is_finite() {
        return Err("the matrix holds NaN or an infinity".into());
    }
    let (mut r0, mut r1, mut r2, mut r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
    if clip_z_gl {
        // The depth buffer holds (z/w + 1) / 2: the depth row becomes (z + w) / 2.
        r2 = (r2 + r3) * 0.5;
    }
    let w_scale = row_scale(r3);
    if w_scale == 0.0 {
        return Err("the w row is zero (singular matrix)".into());
    }
    let ortho = if is_zero(r3.x, w_scale) && is_zero(r3.y, w_scale) && is_zero(r3.z, w_scale) && r3.w != 0.0 {
        true
    } else if is_zero(r3.x, w_scale) && is_zero(r3.y, w_scale) && is_zero(r3.w, w_scale) && r3.z != 0.0 {
        false
    } else {
        return Err(format!(
            "not a perspective or orthographic projection: its w row is ({}, {}, {}, {}), not (0, 0, ±1, 0) or (0, 0, 0, 1)",
            r3.x, r3.y, r3.z, r3.w
        ));
    };
    // Scale so that w is the forward distance (perspective) or 1 (orthographic); a projective
    // matrix times a constant is the same projection.
    let k = if ortho { r3.w } else { r3.z.abs() };
    (r0, r1, r2, r3) = (r0 / k, r1 / k, r2 / k, r3 / k);
    let (sx, sy) = (r0.x, r1.y);
    if !is_zero(r0.y, row_scale(r0)) || !is_zero(r1.x, row_scale(r1)) {
        return Err(format!("a skewed or rotated projection (x row {:?}, y row {:?}) is not supported", r0, r1));
    }
    if sx == 0.0 || sy == 0.0 {
        return Err("the x or y scale is zero (singular matrix)".into());
    }
    if sx < 0.0 {
        return Err("view-space x is mirrored (negative x scale); the library takes x to the right".into());
    }
    let depth_scale = row_scale(r2);
    if !is_zero(r2.x, depth_scale) || !is_zero(r2.y, depth_scale) {
        return Err(format!(
            "an oblique depth plane (depth row {:?}) is not supported: depth must depend on z alone",
            r2
        ));
    }
    // The terms that move the frustum's centre: z-proportional for perspective (c·z / z),
    // constant for orthographic; the other pair must be zero.
    let (shift_terms, stray) = if ortho { ([r0.w, r1.w], [r0.z, r1.z]) } else { ([r0.z, r1.z], [r0.w, r1.w]) };
    if !is_zero(stray[0], row_scale(r0)) || !is_zero(stray[1], row_scale(r1)) {
        return Err(format!(
            "not a camera projection: x / y terms ({}, {}) that {}",
            stray[0],
            stray[1],
            if ortho { "scale with z in an orthographic matrix" } else { "do not scale with z in a perspective matrix" }
        ));
    }
    let right_handed_w = !ortho && r3.z < 0.0;
    // In the forward distance f: z = f (left-handed) or -f (right-handed), so the shift terms
    // and the depth row's z coefficient take the handedness' sign.
    let shift = |right_handed: bool| {
        let s = if right_handed && !ortho { -1.0 } else { 1.0 };
        [shift_terms[0] * s, shift_terms[1] * s]
    };

    let (near, far, reversed, right_handed) = if ortho {
        ortho_depth(r2.z, r2.w)?
    } else {
        let a = if right_handed_w { -r2.z } else { r2.z };
        let (n, f, rev) = perspective_depth(a, r2.w)?;
        (n, f, rev, right_handed_w)
    };
    let shift = shift(right_handed);
    for (axis, (s, limit)) in ["x", "y"].iter().zip(shift.iter().zip(max_shift)) {
        if s.abs() > limit {
            return Err(format!(
                "the frustum's centre is {s:.4} NDC off in {axis}, beyond the {limit} that m_ProjectionCenter takes"
            ));
        }
    }
    let (fov, aspect) = if ortho { (2.0 / sy.abs(), sy.abs() / sx) } else { (2.0 * (1.0 / sy.abs()).atan(), sy.abs() / sx) };
    Ok(Projection { fov, aspect, near, far, ortho, reversed, right_handed, rows_bottom_up: sy > 0.0, shift })
}

/// Near, far and the convention of `d = a + b / f` (f the forward distance).
fn perspective_depth(a: f64, b: f64) -> Result<(f64, f64, bool), String> {
    if b == 0.0 {
        return Err("depth does not vary with distance (singular matrix)".into());
    }
    let infinite = f64::INFINITY;
    if b < 0.0 {
        // Standard: d(near) = 0, d(far) = 1 (a = 1: infinite).
        let near = -b / a;
        if !(a > 0.0 && near.is_finite()) {
            return Err(format!("the near plane is at or behind the camera (depth {a} + {b} / z)"));
        }
        let far = if a - 1.0 > 0.0 { b / (1.0 - a) } else if 1.0 - a <= INFINITE_SLACK { infinite } else {
            return Err(format!("depth never reaches 1 in front of the camera (depth {a} + {b} / z)"));
        };
        Ok((near, far, false))
    } else {
        // Reversed: d(near) = 1, d(far) = 0 (a = 0: infinite).
        let near = b / (1.0 - a);
        if !(a < 1.0 && near > 0.0) {
            return Err(format!("the near plane is at or behind the camera (depth {a} + {b} / z)"));
        }
        let far = if a < 0.0 { -b / a } else if a <= INFINITE_SLACK { infinite } else {
            return Err(format!("depth never reaches 0 in front of the camera (depth {a} + {b} / z)"));
        };
        Ok((near, far, true))
    }
}

/// Near, far, reversed and right-handed of an orthographic `d = e·z + b`: of the four readings
/// (left- or right-handed, standard or reversed) the one with 0 < near < far.
fn ortho_depth(e: f64, b: f64) -> Result<(f64, f64, bool, bool), String> {
    if e == 0.0 {
        return Err("depth does not vary with z (singular matrix)".into());
    }
    for right_handed in [false, true] {
        // d = a·f + b in the forward distance f.
        let a = if right_handed { -e } else { e };
        let (near, far, reversed) = if a > 0.0 { (-b / a, (1.0 - b) / a, false) } else { ((1.0 - b) / a, -b / a, true) };
        if near > 0.0 && far > near {
            return Ok((near, far, reversed, right_handed));
        }
    }
    Err(format!(
        "the orthographic near plane is at or behind the camera (depth {e}·z + {b}); the library needs 0 < near < far"
    ))
}
