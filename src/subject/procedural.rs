//! The embedded default subject, generated deterministically by our own code.
//!
//! Each part (palm, thumb, four fingers, a wrist stub) is a parametric closed tube around a
//! bent centre line (superellipse cross-section, rounded caps at both ends) with its own
//! rectangular UV chart: u runs around the tube (seam on the tube's +X side), v along it.
//! Fingers overlap the palm instead of being stitched to it; opacity comes from the union of
//! the parts. The fine mesh samples the same surfaces at twice the rate in u and v (4× the
//! triangles) and displaces them along the normal (knuckle creases, raised nails), so it shares
//! the UV parameterisation and the skinning by construction.

use super::material::Material;
use super::mesh::Mesh;
use super::skeleton::{Skeleton, FINGERS, JOINT_COUNT, PALM, THUMB, WRIST};
use crate::math::{smoothstep, Side};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, PI, TAU};

/// Part ids (also the chart index).
pub const PART_PALM: u8 = 0;
pub const PART_THUMB: u8 = 1;
/// Index, middle, ring, little are parts 2..=5.
pub const PART_WRIST: u8 = 6;
pub const PART_NAMES: [&str; 7] = ["palm", "thumb", "index", "middle", "ring", "little", "wrist"];

#[derive(Clone, Copy, Debug)]
struct Node {
    p: Vec3,
    y: Vec3,
    rx: f32,
    ry: f32,
    /// Joint that moves the segment starting at this node.
    joint: u16,
}

#[derive(Clone, Debug)]
struct Tube {
    part: u8,
    nodes: Vec<Node>,
    s: Vec<f32>,
    cap0: f32,
    cap1: f32,
    exponent: f32,
    n_around: usize,
    n_cap: usize,
    n_body: usize,
}

/// A chart: where a part's (u, v) ∈ [0,1]² lands in the atlas.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Chart {
    pub part: u8,
    pub min: Vec2,
    pub size: Vec2,
}

impl Tube {
    fn new(part: u8, nodes: Vec<Node>, cap0: f32, cap1: f32, exponent: f32, res: [usize; 3]) -> Tube {
        let mut s = vec![0.0];
        for w in nodes.windows(2) {
            s.push(s.last().unwrap() + w[0].p.distance(w[1].p));
        }
        Tube { part, nodes, s, cap0, cap1, exponent, n_around: res[0], n_cap: res[1], n_body: res[2] }
    }
    fn body_len(&self) -> f32 {
        *self.s.last().unwrap()
    }
    fn cap_arc(&self, cap: f32) -> f32 {
        cap * FRAC_PI_2
    }
    fn total(&self) -> f32 {
        self.cap_arc(self.cap0) + self.body_len() + self.cap_arc(self.cap1)
    }
    fn circumference(&self) -> f32 {
        let r: f32 = self.nodes.iter().map(|n| n.rx + n.ry).sum::<f32>() / self.nodes.len() as f32;
        PI * r * 1.05
    }
    /// Centre line at body coordinate s (clamped): position, frame axes, radii, tangent.
    fn axis(&self, s: f32) -> (Vec3, Vec3, Vec3, f32, f32, Vec3) {
        let s = s.clamp(0.0, self.body_len());
        let i = (0..self.nodes.len() - 1).find(|&i| s <= self.s[i + 1]).unwrap_or(self.nodes.len() - 2);
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        let t = ((s - self.s[i]) / (self.s[i + 1] - self.s[i]).max(1e-9)).clamp(0.0, 1.0);
        let p = a.p.lerp(b.p, t);
        // Tangent blended across nodes so frames turn smoothly through bends.
        let seg = |k: usize| (self.nodes[k + 1].p - self.nodes[k].p).normalize();
        let d0 = if i > 0 { (seg(i - 1) + seg(i)).normalize() } else { seg(i) };
        let d1 = if i + 2 < self.nodes.len() { (seg(i) + seg(i + 1)).normalize() } else { seg(i) };
        let dir = d0.lerp(d1, t).normalize();
        let y = a.y.lerp(b.y, t);
        let y = (y - dir * dir.dot(y)).normalize();
        let x = y.cross(dir);
        (p, x, y, a.rx + (b.rx - a.rx) * t, a.ry + (b.ry - a.ry) * t, dir)
    }
    /// Map v ∈ [0,1] to (body s, cap radial scale, axial offset beyond the body ends).
    fn along(&self, v: f32) -> (f32, f32, f32) {
        let l = v * self.total();
        let a0 = self.cap_arc(self.cap0);
        let len = self.body_len();
        if l < a0 {
            let beta = (1.0 - l / a0) * FRAC_PI_2;
            (0.0, beta.cos(), -self.cap0 * beta.sin())
        } else if l <= a0 + len {
            (l - a0, 1.0, 0.0)
        } else {
            let beta = ((l - a0 - len) / self.cap_arc(self.cap1)).min(1.0) * FRAC_PI_2;
            (len, beta.cos(), self.cap1 * beta.sin())
        }
    }
    /// Surface point of the undisplaced tube at (u, v).
    fn point(&self, u: f32, v: f32) -> Vec3 {
        let (s, scale, ax) = self.along(v);
        let (c, x, y, rx, ry, dir) = self.axis(s);
        let a = TAU * u;
        let e = 2.0 / self.exponent;
        let (ca, sa) = (a.cos(), a.sin());
        let cx = ca.signum() * ca.abs().powf(e);
        let cy = sa.signum() * sa.abs().powf(e);
        c + dir * ax + (x * (rx * cx) + y * (ry * cy)) * scale
    }
    /// Outward normal of the undisplaced tube, by central differences (axial at the poles).
    fn normal(&self, u: f32, v: f32) -> Vec3 {
        let h = 1e-3;
        let du = self.point(u + h, v) - self.point(u - h, v);
        let dv = self.point(u, (v + h).min(1.0)) - self.point(u, (v - h).max(0.0));
        let n = dv.cross(du);
        let (s, _, ax) = self.along(v);
        let (c, .., dir) = self.axis(s);
        let out = self.point(u, v) - (c + dir * ax * 0.5);
        let n = n.normalize_or_zero();
        if n == Vec3::ZERO || !n.is_finite() {
            return if v < 0.5 { -dir } else { dir };
        }
        if n.dot(out) < 0.0 {
            -n
        } else {
            n
        }
    }
    /// v samples: caps uniform in angle, body uniform in length.
    fn v_samples(&self) -> Vec<f32> {
        let t = self.total();
        let a0 = self.cap_arc(self.cap0) / t;
        let a1 = self.cap_arc(self.cap1) / t;
        let mut v = Vec::new();
        for k in 0..self.n_cap {
            v.push(a0 * k as f32 / self.n_cap as f32);
        }
        for k in 0..self.n_body {
            v.push(a0 + (1.0 - a0 - a1) * k as f32 / self.n_body as f32);
        }
        for k in 0..=self.n_cap {
            v.push(1.0 - a1 + a1 * k as f32 / self.n_cap as f32);
        }
        v
    }
    /// Skin weights at body coordinate s: the segment's joint, blended near interior nodes.
    fn skin(&self, s: f32) -> Vec<(u16, f32)> {
        let mut w: Vec<(u16, f32)> = vec![(self.nodes[0].joint, 1.0)];
        for i in 1..self.nodes.len() - 1 {
            let half = 0.7 * self.nodes[i].rx.max(self.nodes[i].ry);
            let t = smoothstep(self.s[i] - half, self.s[i] + half, s);
            if t <= 0.0 {
                break;
            }
            for e in w.iter_mut() {
                e.1 *= 1.0 - t;
            }
            w.push((self.nodes[i].joint, t));
        }
        w
    }
}

fn node(p: Vec3, y_hint: Vec3, dir: Vec3, rx: f32, ry: f32, joint: usize) -> Node {
    let y = (y_hint - dir * dir.dot(y_hint)).normalize();
    Node { p, y, rx, ry, joint: joint as u16 }
}

fn tubes(sk: &Skeleton, res_scale: usize) -> Vec<Tube> {
    let p = &sk.rest_position;
    let r = &sk.radius;
    let k = res_scale;
    let mut out = Vec::new();
    // Palm: rounded box from the wrist crease to the knuckle line.
    let knuckle_x0 = p[FINGERS[0] + 1].x - r[FINGERS[0] + 1];
    let knuckle_x1 = p[FINGERS[3] + 1].x + r[FINGERS[3] + 1];
    let zc = -0.004;
    let ze = p[FINGERS[1] + 1].z + 0.006;
    let palm_nodes = (0..5)
        .map(|i| {
            let t = i as f32 / 4.0;
            let z = zc + (ze - zc) * t;
            let hw = 0.030 + 0.5 * (knuckle_x1 - knuckle_x0 - 0.060) * t;
            let cx = 0.5 * (knuckle_x0 + knuckle_x1) * t;
            let ht = 0.0125 + 0.003 * (PI * t).sin() - 0.002 * t;
            node(Vec3::new(cx, -0.001, z), Vec3::Y, Vec3::NEG_Z, hw, ht, if t < 0.5 { WRIST } else { PALM })
        })
        .collect();
    out.push(Tube::new(PART_PALM, palm_nodes, 0.010, 0.012, 3.5, [28 * k, 4 * k, 20 * k]));
    // Thumb: from the carpometacarpal joint (thenar) to the tip.
    let th: Vec<usize> = (THUMB..THUMB + 4).collect();
    let dorsal = sk.rest_rotation[THUMB] * Vec3::Y;
    let tip_dir = (p[th[3]] - p[th[2]]).normalize();
    let end = p[th[3]] - tip_dir * r[th[3]];
    let mut nodes = Vec::new();
    for (i, &j) in th.iter().enumerate().take(3) {
        let dir = (p[th[i + 1]] - p[j]).normalize();
        let rr = r[j];
        nodes.push(node(p[j], dorsal, dir, rr * 1.05, rr * 0.92, j));
    }
    nodes.push(node(end, dorsal, tip_dir, r[th[3]] * 1.05, r[th[3]] * 0.92, th[2]));
    out.push(Tube::new(PART_THUMB, nodes, r[THUMB] * 0.9, r[th[3]], 2.0, [14 * k, 3 * k, 16 * k]));
    // Fingers: from inside the palm through MCP, PIP, DIP to the tip.
    for (f, &b) in FINGERS.iter().enumerate() {
        let dir = (p[b + 2] - p[b + 1]).normalize();
        let meta = (p[b + 1] - p[b]).normalize();
        let start = p[b + 1] - meta * 0.020;
        let end = p[b + 4] - dir * r[b + 4];
        let mut nodes = vec![node(start, Vec3::Y, meta, r[b + 1] * 1.08, r[b + 1] * 0.9, b)];
        for j in b + 1..b + 4 {
            let d = (p[j + 1] - p[j]).normalize();
            nodes.push(node(p[j], Vec3::Y, d, r[j] * 1.06, r[j] * 0.9, j));
        }
        nodes.push(node(end, Vec3::Y, dir, r[b + 4] * 1.04, r[b + 4] * 0.9, b + 3));
        out.push(Tube::new(PART_THUMB + 1 + f as u8, nodes, r[b + 1] * 0.8, r[b + 4], 2.2, [12 * k, 3 * k, 18 * k]));
    }
    // Wrist stub, towards the forearm (+Z).
    let nodes = vec![
        node(Vec3::new(0.0, -0.001, -0.006), Vec3::Y, Vec3::Z, 0.029, 0.017, WRIST),
        node(Vec3::new(0.0, -0.001, 0.045), Vec3::Y, Vec3::Z, 0.027, 0.019, WRIST),
    ];
    out.push(Tube::new(PART_WRIST, nodes, 0.008, 0.010, 2.6, [20 * k, 3 * k, 5 * k]));
    out
}

/// Pack the charts in rows, every row filling the atlas width, choosing the split of parts
/// into rows that keeps texel density most uniform and isotropic. Returns one chart per part.
fn layout(tubes: &[Tube], gutter: f32) -> Vec<Chart> {
    let n = tubes.len();
    let circ: Vec<f32> = tubes.iter().map(|t| t.circumference()).collect();
    let len: Vec<f32> = tubes.iter().map(|t| t.total()).collect();
    let mut best = (f32::INFINITY, Vec::new());
    for rows in 1..=3usize {
        let combos = rows.pow(n as u32);
        for code in 0..combos {
            let mut assign = vec![0usize; n];
            let mut c = code;
            for a in assign.iter_mut() {
                *a = c % rows;
                c /= rows;
            }
            if (0..rows).any(|r| !assign.contains(&r)) {
                continue;
            }
            let charts = rows_to_charts(&assign, rows, &circ, &len, gutter, tubes);
            let mut cost = 0.0;
            let dens: Vec<f32> = (0..n).map(|i| (charts[i].size.x / circ[i]) * (charts[i].size.y / len[i])).collect();
            let mean = dens.iter().map(|d| d.ln()).sum::<f32>() / n as f32;
            for i in 0..n {
                let aniso = (charts[i].size.y / len[i]) / (charts[i].size.x / circ[i]);
                cost += aniso.ln().powi(2) + 0.5 * (dens[i].ln() - mean).powi(2);
            }
            if cost < best.0 {
                best = (cost, charts);
            }
        }
    }
    best.1
}

fn rows_to_charts(assign: &[usize], rows: usize, circ: &[f32], len: &[f32], g: f32, tubes: &[Tube]) -> Vec<Chart> {
    let n = assign.len();
    let mut h = vec![0.0f32; rows];
    let mut rho = vec![0.0f32; rows];
    for r in 0..rows {
        let members: Vec<usize> = (0..n).filter(|&i| assign[i] == r).collect();
        let c: f32 = members.iter().map(|&i| circ[i]).sum();
        rho[r] = (1.0 - g * (members.len() as f32 + 1.0)) / c;
        let mean_len = members.iter().map(|&i| len[i]).sum::<f32>() / members.len() as f32;
        h[r] = rho[r] * mean_len;
    }
    let f = (1.0 - g * (rows as f32 + 1.0)) / h.iter().sum::<f32>();
    let mut charts = vec![Chart { part: 0, min: Vec2::ZERO, size: Vec2::ZERO }; n];
    let mut y = g;
    for r in 0..rows {
        let mut x = g;
        for i in (0..n).filter(|&i| assign[i] == r) {
            let w = circ[i] * rho[r];
            charts[i] = Chart { part: tubes[i].part, min: Vec2::new(x, y), size: Vec2::new(w, h[r] * f) };
            x += w + g;
        }
        y += h[r] * f + g;
    }
    charts
}

/// Fine-surface displacement along the normal (metres): knuckle creases and raised nails.
fn displacement(t: &Tube, u: f32, v: f32) -> f32 {
    let (s, _, ax) = t.along(v);
    let a = TAU * u;
    let dorsal = a.sin().max(0.0);
    let palmar = (-a.sin()).max(0.0);
    let mut d = 0.0;
    if t.part == PART_PALM {
        // Two palmar creases across the palm.
        let len = t.body_len();
        for (c, depth) in [(0.55, 0.00035), (0.75, 0.0003)] {
            d -= depth * palmar.powi(2) * (-((s - c * len) / 0.0008).powi(2)).exp();
        }
        return d;
    }
    if t.part == PART_WRIST {
        return 0.0;
    }
    for i in 1..t.nodes.len() - 1 {
        let sj = t.s[i];
        for k in -1..=1 {
            let c = sj + k as f32 * 0.0018;
            d -= 0.00035 * dorsal.powi(2) * (-((s - c) / 0.0005).powi(2)).exp();
        }
        d -= 0.0004 * palmar.powi(2) * (-((s - sj) / 0.0007).powi(2)).exp();
    }
    d + 0.0005 * nail_mask(t, u, s, ax)
}

/// 1 on the nail plate (dorsal side of the last phalanx), 0 elsewhere, smooth at the edges.
fn nail_mask(t: &Tube, u: f32, s: f32, ax: f32) -> f32 {
    if t.part == PART_PALM || t.part == PART_WRIST {
        return 0.0;
    }
    let last = t.nodes.len() - 2;
    let (s0, s1) = (t.s[last], t.s[last + 1]);
    let s_eff = s + ax.max(0.0);
    let start = s0 + 0.35 * (s1 - s0);
    let end = s1 + 0.55 * t.cap1;
    let along = smoothstep(start, start + 0.0015, s_eff) * (1.0 - smoothstep(end - 0.0012, end, s_eff));
    // a = π/2 is the nail side (+Y of the finger frame).
    let da = (TAU * u - FRAC_PI_2).abs();
    let across = 1.0 - smoothstep(0.45, 0.65, da);
    along * across
}

/// The generated parts of one hand: coarse and fine meshes, charts and material.
pub struct Generated {
    pub coarse: Mesh,
    pub fine: Mesh,
    pub charts: Vec<Chart>,
    pub material: Material,
}

/// Generate the right-hand geometry for `sk` (left hands are mirrored by the caller).
pub fn generate(sk: &Skeleton) -> Generated {
    assert_eq!(sk.side, Side::Right, "the generator builds the right hand; mirror for the left");
    let coarse_t = tubes(sk, 1);
    let charts = layout(&coarse_t, 1.0 / 256.0);
    let coarse = build_mesh(&coarse_t, &charts, 1, false);
    let fine = build_mesh(&coarse_t, &charts, 2, true);
    let material = Material::generate(512, |uv| {
        let (i, u, v) = chart_at(&charts, uv)?;
        let t = &coarse_t[i];
        let (s, _, ax) = t.along(v);
        Some((t.part, nail_mask(t, u, s, ax), displacement(t, u, v), (TAU * u).sin()))
    });
    Generated { coarse, fine, charts, material }
}

fn chart_at(charts: &[Chart], uv: Vec2) -> Option<(usize, f32, f32)> {
    charts.iter().enumerate().find_map(|(i, c)| {
        let l = (uv - c.min) / c.size;
        (l.x >= 0.0 && l.x <= 1.0 && l.y >= 0.0 && l.y <= 1.0).then_some((i, l.x, l.y))
    })
}

fn build_mesh(tubes: &[Tube], charts: &[Chart], sub: usize, displace: bool) -> Mesh {
    let mut m = Mesh::default();
    for (t, chart) in tubes.iter().zip(charts) {
        let mut vs = t.v_samples();
        if sub > 1 {
            let mut f = Vec::new();
            for w in vs.windows(2) {
                for k in 0..sub {
                    f.push(w[0] + (w[1] - w[0]) * k as f32 / sub as f32);
                }
            }
            f.push(*vs.last().unwrap());
            vs = f;
        }
        let na = t.n_around * sub;
        let base = m.positions.len() as u32;
        for &v in &vs {
            let (s, _, _) = t.along(v);
            let sw = t.skin(s);
            for i in 0..=na {
                let u = i as f32 / na as f32;
                let mut p = t.point(u, v);
                if displace {
                    p += t.normal(u, v) * displacement(t, u, v);
                }
                m.positions.push(p);
                m.uvs.push(chart.min + Vec2::new(u, v) * chart.size);
                let (j, w) = skin_entry(t, &sw, p);
                m.joints.push(j);
                m.weights.push(w);
            }
        }
        let row = (na + 1) as u32;
        let mut tris = Vec::new();
        for r in 0..vs.len() as u32 - 1 {
            for i in 0..na as u32 {
                let a = base + r * row + i;
                let b = a + 1;
                let c = b + row;
                let d = a + row;
                for tri in [[a, c, b], [a, d, c]] {
                    let [p0, p1, p2] = tri.map(|x| m.positions[x as usize]);
                    if (p1 - p0).cross(p2 - p0).length_squared() > 1e-18 {
                        tris.push(tri);
                    }
                }
            }
        }
        // Orient outward: compare the first sizeable triangle with the analytic normal.
        let probe = tris[tris.len() / 2];
        let [p0, p1, p2] = probe.map(|x| m.positions[x as usize]);
        let c = (p0 + p1 + p2) / 3.0;
        let (s, _, ax) = t.along(0.5);
        let (ctr, .., dir) = t.axis(s);
        if (p1 - p0).cross(p2 - p0).dot(c - (ctr + dir * ax)) < 0.0 {
            for tri in &mut tris {
                tri.swap(1, 2);
            }
        }
        m.tri_part.extend(std::iter::repeat_n(t.part, tris.len()));
        m.triangles.extend(tris);
    }
    m.compute_normals();
    m
}

fn skin_entry(t: &Tube, sw: &[(u16, f32)], p: Vec3) -> ([u16; 4], [f32; 4]) {
    let mut w: Vec<(u16, f32)> = if t.part == PART_PALM {
        // The palm follows the wrist near the wrist and the metacarpals towards the knuckles,
        // each metacarpal weighted by how close it runs (across the palm) to this point.
        let zc = t.nodes[0].p.z;
        let ze = t.nodes.last().unwrap().p.z;
        let ramp = smoothstep(0.35, 1.0, (p.z - zc) / (ze - zc));
        let xs: Vec<f32> = (0..4).map(|f| t.nodes.last().unwrap().p.x - 0.028 + 0.019 * f as f32).collect();
        let g: Vec<f32> = xs.iter().map(|x| (-((p.x - x) / 0.012).powi(2)).exp() + 1e-6).collect();
        let sum: f32 = g.iter().sum();
        let mut w = vec![(WRIST as u16, 1.0 - ramp)];
        for f in 0..4 {
            w.push((FINGERS[f] as u16, ramp * g[f] / sum));
        }
        w
    } else {
        sw.to_vec()
    };
    // Merge duplicates, keep the 4 largest, renormalise.
    w.sort_by_key(|e| e.0);
    w.dedup_by(|a, b| {
        if a.0 == b.0 {
            b.1 += a.1;
            true
        } else {
            false
        }
    });
    w.sort_by(|a, b| b.1.total_cmp(&a.1));
    w.truncate(4);
    let sum: f32 = w.iter().map(|e| e.1).sum();
    let mut j = [0u16; 4];
    let mut ww = [0.0f32; 4];
    for (k, e) in w.iter().enumerate() {
        j[k] = e.0;
        ww[k] = e.1 / sum;
    }
    debug_assert!(j.iter().all(|&x| (x as usize) < JOINT_COUNT));
    (j, ww)
}

/// Mirror a right-hand mesh into a left-hand one (X flipped, winding reversed).
pub fn mirror_mesh(m: &Mesh) -> Mesh {
    let f = Vec3::new(-1.0, 1.0, 1.0);
    Mesh {
        positions: m.positions.iter().map(|p| *p * f).collect(),
        normals: m.normals.iter().map(|p| *p * f).collect(),
        uvs: m.uvs.clone(),
        joints: m.joints.clone(),
        weights: m.weights.clone(),
        triangles: m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
        tri_part: m.tri_part.clone(),
    }
}
