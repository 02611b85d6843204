//! Small geometry helpers on top of glam (no I/O).

use glam::{Mat3, Quat, Vec2, Vec3};

/// Hand side. The default subject's right hand is modelled; the left is its mirror image in X.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Right,
    Left,
}

impl Side {
    /// +1 for the right hand, -1 for the left: the sign of abduction and twist (see `pose`).
    pub fn sign(self) -> f32 {
        match self {
            Side::Right => 1.0,
            Side::Left => -1.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
}

/// An orthonormal frame: columns are tangent (x), bitangent (y), normal (z).
pub fn frame_from_normal_tangent(n: Vec3, t: Vec3) -> Mat3 {
    let n = n.normalize_or(Vec3::Z);
    let mut t = (t - n * n.dot(t)).normalize_or_zero();
    if t == Vec3::ZERO {
        t = n.any_orthonormal_vector();
    }
    let b = n.cross(t);
    Mat3::from_cols(t, b, n)
}

/// Closest point on triangle (a, b, c) to p, returned as barycentric weights (Ericson, RTCD 5.1.5).
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return Vec3::new(1.0, 0.0, 0.0);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return Vec3::new(0.0, 1.0, 0.0);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return Vec3::new(1.0 - v, v, 0.0);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return Vec3::new(0.0, 0.0, 1.0);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return Vec3::new(1.0 - w, 0.0, w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return Vec3::new(0.0, 1.0 - w, w);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    Vec3::new(1.0 - v - w, v, w)
}

/// Barycentric coordinates of 2-D point p in triangle (a, b, c); None for a degenerate triangle.
pub fn barycentric_2d(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> Option<Vec3> {
    let v0 = b - a;
    let v1 = c - a;
    let v2 = p - a;
    let den = v0.x * v1.y - v1.x * v0.y;
    if den.abs() < 1e-20 {
        return None;
    }
    let v = (v2.x * v1.y - v1.x * v2.y) / den;
    let w = (v0.x * v2.y - v2.x * v0.y) / den;
    Some(Vec3::new(1.0 - v - w, v, w))
}

/// Tangent (dP/du) and bitangent (dP/dv) of a triangle from its positions and UVs.
pub fn triangle_tangents(p: [Vec3; 3], uv: [Vec2; 3]) -> (Vec3, Vec3) {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let d1 = uv[1] - uv[0];
    let d2 = uv[2] - uv[0];
    let det = d1.x * d2.y - d2.x * d1.y;
    if det.abs() < 1e-20 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let r = 1.0 / det;
    ((e1 * d2.y - e2 * d1.y) * r, (e2 * d1.x - e1 * d2.x) * r)
}

/// A quaternion is usable as a rotation if finite and not (near) zero length.
pub fn quat_is_valid(q: Quat) -> bool {
    normalize_quat(q).is_some()
}

/// `q` as a unit quaternion, normalised in f64 so that any finite input works (in f32 a
/// component of 1e20 overflows the squared length to infinity and normalises to zero; found
/// by the request fuzz target); None for a non-finite or (near) zero one.
pub fn normalize_quat(q: Quat) -> Option<Quat> {
    if !q.is_finite() {
        return None;
    }
    let v = q.to_array().map(|c| c as f64);
    let len = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if len.is_nan() || len <= 1e-6 {
        return None;
    }
    Some(Quat::from_array(v.map(|c| (c / len) as f32)))
}

/// sRGB electro-optical transfer: encoded [0,1] → linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear → sRGB encoded [0,1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Deterministic, dependency-free PRNG (SplitMix64) for seeded samplers and procedural content.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    /// Uniform direction on the unit sphere.
    pub fn unit_vector(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let a = self.range(0.0, std::f32::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * a.cos(), r * a.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_normalise_at_any_finite_scale() {
        for k in [1e-5f32, 1.0, 1e20, 3e38] {
            let q = normalize_quat(Quat::from_xyzw(0.6 * k, 0.0, 0.0, 0.8 * k)).unwrap();
            assert!(q.is_normalized() && (q.x - 0.6).abs() < 1e-6 && (q.w - 0.8).abs() < 1e-6, "{k}: {q:?}");
        }
        // The fuzzer's input: one component 2e35, the rest ordinary.
        let q = normalize_quat(Quat::from_xyzw(2.1132952e35, 0.0, 0.0, 0.9872807)).unwrap();
        assert!(q.is_normalized() && q.x == 1.0, "{q:?}");
        for bad in [
            Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
            Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
            Quat::from_xyzw(1e-7, 0.0, 0.0, 0.0),
        ] {
            assert!(normalize_quat(bad).is_none(), "{bad:?}");
        }
    }

    #[test]
    fn closest_point_inside_and_at_vertex() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let w = closest_point_on_triangle(Vec3::new(0.25, 0.25, 1.0), a, b, c);
        assert!((w - Vec3::new(0.5, 0.25, 0.25)).length() < 1e-6);
        let w = closest_point_on_triangle(Vec3::new(-1.0, -1.0, 0.0), a, b, c);
        assert_eq!(w, Vec3::new(1.0, 0.0, 0.0));
        let w = closest_point_on_triangle(Vec3::new(1.0, 1.0, 0.0), a, b, c);
        assert!((w - Vec3::new(0.0, 0.5, 0.5)).length() < 1e-6);
    }

    #[test]
    fn srgb_round_trip() {
        for i in 0..=20 {
            let x = i as f32 / 20.0;
            assert!((linear_to_srgb(srgb_to_linear(x)) - x).abs() < 1e-5);
        }
    }
}
