//! Texture delivery's client draw on the CPU: the coarse mesh, posed, rasterised with a relit
//! UV map, as the browser viewer draws it (`src/server/web/viewer.js`): a z-buffer, UVs
//! interpolated perspective-correctly, bilinear lookups kept half a texel inside each
//! triangle's UV chart. It is the reference that texture mode's image error is measured with
//! (`relit bench trade`, the `delivery` rows); it samples the linear texel colours, before the
//! tone map and 8-bit rounding the wire adds.

use crate::camera::Camera;
use crate::mvp::march::Image;
use crate::subject::mesh::{Mesh, Posed};
use glam::Vec3A;

/// A posed mesh and the texture it is drawn with.
pub struct Textured<'a> {
    pub mesh: &'a Mesh,
    pub posed: &'a Posed,
    /// Each vertex's UV chart (u min, v min, u max, v max): `subject::gltf::chart_rects`.
    pub charts: &'a [[f32; 4]],
    /// `res`² linear colours, row v = 0 first, off-chart texels filled.
    pub texture: &'a [[f32; 3]],
    pub res: usize,
}

impl Textured<'_> {
    /// Bilinear lookup at `uv`, clamped half a texel inside `chart`.
    pub fn sample(&self, uv: [f32; 2], chart: [f32; 4]) -> [f32; 3] {
        let r = self.res as f32;
        let h = 0.5 / r;
        let u = uv[0].clamp(chart[0] + h, (chart[2] - h).max(chart[0] + h));
        let v = uv[1].clamp(chart[1] + h, (chart[3] - h).max(chart[1] + h));
        let (x, y) = (u * r - 0.5, v * r - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |xi: f32, yi: f32| {
            let xi = (xi as isize).clamp(0, self.res as isize - 1) as usize;
            let yi = (yi as isize).clamp(0, self.res as isize - 1) as usize;
            self.texture[yi * self.res + xi]
        };
        let (a, b, c, d) = (at(x0, y0), at(x0 + 1.0, y0), at(x0, y0 + 1.0), at(x0 + 1.0, y0 + 1.0));
        std::array::from_fn(|k| (a[k] * (1.0 - fx) + b[k] * fx) * (1.0 - fy) + (c[k] * (1.0 - fx) + d[k] * fx) * fy)
    }
}

/// Draw `meshes` seen by `cam` into `out` (premultiplied RGBA, alpha 1 on the mesh; depth
/// along the view axis, +inf elsewhere). Triangles are drawn from both sides; a vertex behind
/// the camera drops its triangle (no near-plane clipping: the hands are in front).
pub fn raster(meshes: &[Textured], cam: &Camera, out: &mut Image) {
    raster_seen(meshes, cam, out, None);
}

/// What a pixel of [`raster_seen`] shows: the mesh (index into its `meshes`), the triangle
/// and the UV it looks the texture up at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seen {
    pub mesh: usize,
    pub tri: u32,
    pub uv: [f32; 2],
}

/// [`raster`], and where `seen` is given, what every pixel shows (`None` off the meshes).
pub fn raster_seen(meshes: &[Textured], cam: &Camera, out: &mut Image, mut seen: Option<&mut Vec<Option<Seen>>>) {
    let (w, h) = (cam.width as usize, cam.height as usize);
    if let Some(s) = seen.as_deref_mut() {
        s.clear();
        s.resize(w * h, None);
    }
    out.resize(w, h);
    out.rgba.iter_mut().for_each(|p| *p = [0.0; 4]);
    out.depth.iter_mut().for_each(|d| *d = f32::INFINITY);
    let inv = cam.world_from_cam.inverse();
    for (mi, m) in meshes.iter().enumerate() {
        let proj: Vec<Option<(f32, f32, f32)>> = m
            .posed
            .positions
            .iter()
            .map(|&p: &Vec3A| {
                let c = inv.transform_point3a(p);
                (c.z < -1e-6).then(|| (cam.cx + cam.fx * c.x / -c.z, cam.cy - cam.fy * c.y / -c.z, -c.z))
            })
            .collect();
        for (ti, t) in m.mesh.triangles.iter().enumerate() {
            let (Some(a), Some(b), Some(c)) = (proj[t[0] as usize], proj[t[1] as usize], proj[t[2] as usize]) else {
                continue;
            };
            let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
            if area.abs() < 1e-12 {
                continue;
            }
            let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as usize;
            let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as usize;
            let x1 = (a.0.max(b.0).max(c.0).ceil() as isize).min(w as isize - 1);
            let y1 = (a.1.max(b.1).max(c.1).ceil() as isize).min(h as isize - 1);
            let uv = t.map(|i| m.mesh.uvs[i as usize]);
            let chart = m.charts[t[0] as usize];
            for y in y0 as isize..=y1 {
                for x in x0 as isize..=x1 {
                    let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                    let w0 = ((b.0 - px) * (c.1 - py) - (b.1 - py) * (c.0 - px)) / area;
                    let w1 = ((c.0 - px) * (a.1 - py) - (c.1 - py) * (a.0 - px)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    // Perspective-correct: interpolate 1/z and uv/z.
                    let (q0, q1, q2) = (w0 / a.2, w1 / b.2, w2 / c.2);
                    let s = q0 + q1 + q2;
                    let z = 1.0 / s;
                    let i = y as usize * w + x as usize;
                    if z >= out.depth[i] {
                        continue;
                    }
                    let u = (q0 * uv[0].x + q1 * uv[1].x + q2 * uv[2].x) * z;
                    let v = (q0 * uv[0].y + q1 * uv[1].y + q2 * uv[2].y) * z;
                    let col = m.sample([u, v], chart);
                    out.depth[i] = z;
                    out.rgba[i] = [col[0], col[1], col[2], 1.0];
                    if let Some(s) = seen.as_deref_mut() {
                        s[i] = Some(Seen { mesh: mi, tri: ti as u32, uv: [u, v] });
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subject::mesh::Mesh;
    use glam::{Vec2, Vec3};

    /// A quad facing the camera, textured with a 2×2 map: pixels at the quad's corners take
    /// the corner texels, the middle their mean, and nothing is drawn off the quad.
    #[test]
    fn a_textured_quad_rasterises_with_bilinear_lookups_inside_its_chart() {
        let mesh = Mesh {
            positions: vec![
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(-1.0, 1.0, 0.0),
            ],
            uvs: vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..Mesh::default()
        };
        let posed = Posed { positions: mesh.positions.iter().map(|&p| p.into()).collect(), normals: Vec::new() };
        // Row v = 0 first: top-left red, top-right green, bottom-left blue, bottom-right white.
        let texture = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
        let charts = vec![[0.0, 0.0, 1.0, 1.0]; 4];
        let cam = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0, 64, 64).unwrap();
        let mut img = Image::default();
        let t = Textured { mesh: &mesh, posed: &posed, charts: &charts, texture: &texture, res: 2 };
        raster(&[t], &cam, &mut img);
        let at = |x: f32, y: f32| {
            let (px, py, _) = cam.project(Vec3A::new(x, y, 0.0)).unwrap();
            img.rgba[py as usize * 64 + px as usize]
        };
        let close = |a: [f32; 4], b: [f32; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 0.08);
        assert!(close(at(-0.95, 0.95), [1.0, 0.0, 0.0, 1.0]), "{:?}", at(-0.95, 0.95));
        assert!(close(at(0.95, 0.95), [0.0, 1.0, 0.0, 1.0]), "{:?}", at(0.95, 0.95));
        assert!(close(at(-0.95, -0.95), [0.0, 0.0, 1.0, 1.0]), "{:?}", at(-0.95, -0.95));
        assert!(close(at(0.0, 0.0), [0.5, 0.5, 0.5, 1.0]), "{:?}", at(0.0, 0.0));
        assert_eq!(img.rgba[0], [0.0; 4], "a corner pixel off the quad");
        assert!(img.depth[0].is_infinite() && (at(0.0, 0.0)[3] - 1.0).abs() < 1e-6);
        // What each pixel shows: the triangle under it and the UV it looks up.
        let mut seen = Vec::new();
        let mut again = Image::default();
        let t = Textured { mesh: &mesh, posed: &posed, charts: &charts, texture: &texture, res: 2 };
        raster_seen(&[t], &cam, &mut again, Some(&mut seen));
        assert_eq!(again.rgba, img.rgba, "the same draw");
        let (px, py, _) = cam.project(Vec3A::new(0.5, -0.5, 0.0)).unwrap();
        let s = seen[py as usize * 64 + px as usize].expect("the quad is under it");
        assert_eq!((s.mesh, s.tri), (0, 0));
        assert!((s.uv[0] - 0.75).abs() < 0.03 && (s.uv[1] - 0.75).abs() < 0.03, "{:?}", s.uv);
        assert_eq!(seen[0], None);
    }

    /// Texture delivery draws the coarse mesh with a texel map of its features: a field that
    /// is linear on every triangle, mapped to texels through the tier's table and read back
    /// with the client's lookup, must give the field itself at every point of the surface, up
    /// to the bilinear filter's blur over a texel. Cap poles (a row of the chart for one
    /// point) and the charts' wrap-around seams are where it did not: the worst points here
    /// are what the viewer shows as dark stars and seam lines at the fingertips.
    #[test]
    fn a_texture_of_a_linear_field_reads_back_the_field_at_the_poles_and_seams() {
        use crate::subject::atlas::TexelTable;
        use crate::subject::{Subject, Tier};
        let subject = Subject::default_subject();
        let mesh = &subject.hands[0].coarse;
        let res = Tier::Lite.spec().uv_res;
        let table = TexelTable::build(mesh, res, 4);
        // A field that turns quickly with the normal, as shading does around a fingertip.
        let dirs = [Vec3::new(0.3, 0.9, 0.3).normalize(), Vec3::new(-0.8, 0.1, 0.6).normalize(), Vec3::Z];
        let field: Vec<[f32; 3]> = mesh.normals.iter().map(|n| dirs.map(|d| n.dot(d).max(0.0))).collect();
        let mut planes = Vec::new();
        crate::features::projection::project(mesh, &table, &field, &mut planes);
        let plane = res * res;
        let fill = &table.source;
        let texture: Vec<[f32; 3]> =
            fill.iter().map(|&t| std::array::from_fn(|c| planes[c * plane + t as usize])).collect();
        let charts = crate::subject::gltf::chart_rects(mesh);
        let posed = Posed { positions: Vec::new(), normals: Vec::new() };
        let tex = Textured { mesh, posed: &posed, charts: &charts, texture: &texture, res };
        let mut err = Vec::new();
        for t in &mesh.triangles {
            let p = t.map(|i| mesh.positions[i as usize]);
            if (p[1] - p[0]).cross(p[2] - p[0]).length_squared() < 1e-18 {
                continue;
            }
            for b in [[1.0 / 3.0; 3], [0.8, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]] {
                let uv = t.iter().zip(b).map(|(&i, w)| mesh.uvs[i as usize] * w).sum::<Vec2>();
                let want: [f32; 3] =
                    std::array::from_fn(|c| t.iter().zip(b).map(|(&i, w)| field[i as usize][c] * w).sum::<f32>());
                let got = tex.sample(uv.to_array(), charts[t[0] as usize]);
                let e = (0..3).map(|c| (got[c] - want[c]).abs()).fold(0.0f32, f32::max);
                err.push(e);
            }
        }
        err.sort_by(f32::total_cmp);
        let q = |f: f64| err[((err.len() - 1) as f64 * f) as usize];
        eprintln!(
            "linear field read back through the lite texture: median {:.4}, 99 % {:.4}, 99.9 % {:.4}, max {:.4} over {} points",
            q(0.5),
            q(0.99),
            q(0.999),
            err[err.len() - 1],
            err.len()
        );
        // Before folds and gutters: 99 % 0.097, 99.9 % 0.28, max 0.74 (the pole rows' halves of
        // no area copied a neighbour texel's point; off-seam texels held the other chart's
        // colour). Now 0.057, 0.11, 0.19: what is left is mostly where two charts lie a texel
        // apart and share the texels between them. (Stopping lookups at the outermost texel
        // centres inside the chart reads 0.054, 0.097, 0.16 here but loses the gutters'
        // continuation across wrap-around seams: the draws' error against the truth and the
        // frame in `relit bench texture` was 1-4 % worse.)
        assert!(q(0.99) < 0.07 && q(0.999) < 0.13 && err[err.len() - 1] < 0.25, "the texture misreads the surface");
    }
}
