//! How well the MVP geometry covers the true hand: the silhouette IoU of the march (alpha > ½)
//! against the fine mesh's pixel coverage (> ½ of stratified sub-pixel rays hit it), and the
//! silhouette band in which the two disagree. `relit bench iou` measures it on the six pose
//! presets (the extreme fist, pinch, point and thumbs_up among them) and seeded random poses,
//! from three cameras, for the right, the left and both hands, at the lite and the paper tier.

use crate::capture::reference::RefScene;
use crate::frame::{Renderer, SceneHand};
use crate::math::{Rng, Side};
use crate::subject::pose::Pose;
use crate::subject::Subject;
use serde::Serialize;
use std::sync::Arc;

/// Intersection over union of two masks (1 when both are empty).
pub fn iou(a: &[bool], b: &[bool]) -> f64 {
    assert_eq!(a.len(), b.len(), "masks of one image");
    let (mut inter, mut union) = (0usize, 0usize);
    for (&x, &y) in a.iter().zip(b) {
        inter += (x && y) as usize;
        union += (x || y) as usize;
    }
    if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    }
}

/// Pixels where the masks disagree, or within `radius` pixels (Chebyshev) of either mask's
/// boundary: the silhouette band. The rest of the union is the interior.
pub fn band(a: &[bool], b: &[bool], w: usize, h: usize, radius: usize) -> Vec<bool> {
    assert!(a.len() == w * h && b.len() == w * h, "masks of a {w}×{h} image");
    // A boundary pixel differs from a 4-neighbour in its mask (image borders count as empty).
    let edge = |m: &[bool], x: usize, y: usize| {
        let v = m[y * w + x];
        let at = |xx: isize, yy: isize| {
            if xx < 0 || yy < 0 || xx >= w as isize || yy >= h as isize {
                false
            } else {
                m[yy as usize * w + xx as usize]
            }
        };
        let (x, y) = (x as isize, y as isize);
        [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)].iter().any(|&(xx, yy)| at(xx, yy) != v)
    };
    let mut seed = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            seed[i] = a[i] != b[i] || ((a[i] || b[i]) && (edge(a, x, y) || edge(b, x, y)));
        }
    }
    // Dilate by `radius` (separable max over rows, then columns).
    let r = radius as isize;
    let mut rows = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            rows[y * w + x] = (-r..=r).any(|d| {
                let xx = x as isize + d;
                xx >= 0 && xx < w as isize && seed[y * w + xx as usize]
            });
        }
    }
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            out[y * w + x] = (-r..=r).any(|d| {
                let yy = y as isize + d;
                yy >= 0 && yy < h as isize && rows[yy as usize * w + x]
            });
        }
    }
    out
}

/// One measured view.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub tier: String,
    pub hands: String,
    pub pose: String,
    pub camera: String,
    pub iou: f64,
    /// Pixels the march covers beyond the true hand, as a share of the true hand's pixels.
    pub extra: f64,
    /// True hand pixels the march misses, as a share of the true hand's pixels.
    pub missed: f64,
    /// Median march depth − mesh depth over the pixels both hit, millimetres (negative: the
    /// march's half-opacity surface stands in front of the mesh).
    pub depth_mm: f64,
}

/// Mean and worst IoU of one (tier, hands) group.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub tier: String,
    pub hands: String,
    pub views: usize,
    pub iou_mean: f64,
    pub iou_min: f64,
    pub worst: String,
    pub extra_mean: f64,
    pub missed_mean: f64,
    /// Mean over views of the median depth offset, millimetres.
    pub depth_mm: f64,
}

/// A named pose for either side of a subject.
pub type NamedPose = (String, Box<dyn Fn(&Subject, Side) -> Pose>);

/// The measured poses: every preset, then `random` seeded random samples.
pub fn poses(random: usize) -> Vec<NamedPose> {
    let mut out: Vec<NamedPose> = Vec::new();
    for name in crate::subject::pose::PRESETS {
        out.push((name.to_string(), Box::new(move |_, side| Pose::preset(name, side).expect("a preset"))));
    }
    for k in 0..random {
        let seed = 0x5117_0000 + k as u64;
        out.push((
            format!("random{k}"),
            Box::new(move |s: &Subject, side| {
                Pose::sample(&mut Rng::new(seed ^ side as u64), &s.hand(side).expect("hand").skeleton)
            }),
        ));
    }
    out
}

/// The march and the true hand seen by one camera.
pub struct Masks {
    pub march: Vec<bool>,
    pub truth: Vec<bool>,
    /// Over the pixels both hit: march depth − mesh depth (metres; negative: the march's
    /// surface stands in front of the mesh).
    pub depth_offset: Vec<f32>,
}

/// Silhouette of `scene` seen by `cam`: the march's and the true one.
pub fn masks(
    renderer: &mut Renderer,
    subject: &Subject,
    scene: &[SceneHand],
    cam: &crate::camera::Camera,
) -> Result<Masks, crate::frame::RenderError> {
    // Alpha does not depend on the light: a black envmap gives the march's coverage.
    let env = crate::envmap::Envmap::new(32, 16, [0.0; 3]);
    let spec = renderer.prepared.spec;
    let grid = crate::envmap::LightGrid::from_envmap(&env, spec.env[0], spec.env[1], 0.0, renderer.knobs().spec_sub);
    let sgrid = crate::features::shading::ShadingGrid::new(&grid);
    renderer.render(scene, &grid, &sgrid, cam)?;
    let march: Vec<bool> = renderer.image.rgba.iter().map(|p| p[3] > 0.5).collect();
    let hands: Vec<_> =
        scene.iter().map(|h| (Arc::new(subject.hand(h.side).expect("hand").clone()), h.pose.clone())).collect();
    let rs = RefScene::new(&hands);
    let truth: Vec<bool> = rs.coverage(cam, 3).iter().map(|&c| c > 0.5).collect();
    let depth_offset = renderer
        .image
        .depth
        .iter()
        .zip(rs.depth(cam))
        .filter(|(m, t)| **m > 0.0 && *t > 0.0)
        .map(|(m, t)| m - t)
        .collect();
    Ok(Masks { march, truth, depth_offset })
}

/// The overlay of a march mask on the true one (straight-alpha RGBA8).
pub fn overlay(march: &[bool], truth: &[bool]) -> Vec<u8> {
    march
        .iter()
        .zip(truth)
        .flat_map(|(&m, &t)| match (m, t) {
            (true, true) => [170, 170, 170, 255],
            (true, false) => [230, 40, 40, 255],
            (false, true) => [40, 80, 230, 255],
            (false, false) => [255, 255, 255, 255],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_counts_overlap_over_union() {
        let a = [true, true, false, false];
        let b = [true, false, true, false];
        assert!((iou(&a, &b) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(iou(&a, &a), 1.0);
        assert_eq!(iou(&[false; 4], &[false; 4]), 1.0);
        assert_eq!(iou(&[true, false], &[false, true]), 0.0);
    }

    #[test]
    fn band_holds_disagreement_and_boundaries_only() {
        // Two 4×4 squares in a 12×12 image, one shifted by a pixel.
        let (w, h) = (12, 12);
        let sq = |x0: usize| {
            (0..w * h).map(|i| (x0..x0 + 4).contains(&(i % w)) && (4..8).contains(&(i / w))).collect::<Vec<_>>()
        };
        let (a, b) = (sq(4), sq(5));
        let b0 = band(&a, &b, w, h, 0);
        // Disagreement: column 4 (a only) and column 8 (b only).
        for y in 4..8 {
            assert!(b0[y * w + 4] && b0[y * w + 8]);
        }
        // Nothing far from both squares, and the radius grows the band.
        assert!(!b0[0] && !b0[11 * w + 11]);
        let b2 = band(&a, &b, w, h, 2);
        assert!(b2[2 * w + 4] && !b2[0]);
        assert!(b2.iter().filter(|x| **x).count() > b0.iter().filter(|x| **x).count());
        // Identical masks: only their boundary ring, the interior pixel of a 4×4 is inside it.
        let same = band(&a, &a, w, h, 0);
        assert!(same[4 * w + 4] && !same[5 * w + 5] && !same[0]);
    }
}
