//! The image loss through the linear march, its silhouette agreement, the negative-colour
//! penalty's schedule, and the spaces a student's loss is taken in.

use crate::error::InvalidValue;

/// Weight of the negative-colour penalty (Eq. 6) at `step` of `total`: strong early, while
/// the outputs settle, then down to a tenth.
pub fn neg_weight(step: usize, total: usize) -> f64 {
    let t = step as f64 / total.max(1) as f64;
    1.0 - 0.9 * t.min(1.0)
}

/// Weight of the image-gradient term that stands in for the paper's VGG loss (no pretrained
/// weights can be fetched here): squared differences of horizontal and vertical pixel
/// differences, which keeps edges and shadow boundaries sharp.
pub const GRAD_WEIGHT: f32 = 0.5;

/// Which pixels the image loss may use: those where the march's silhouette (its alpha > ½)
/// and the target's (alpha > ½) agree. Where they disagree, no texel colour can make the
/// pixel right (the geometry covers a pixel the hand does not, or misses one it does), and a
/// loss there would only push the texels darker or brighter to explain the geometry's error.
pub fn silhouette_agreement(march_alpha: &[f32], target: &[[f32; 4]]) -> Vec<bool> {
    march_alpha.iter().zip(target).map(|(a, t)| (*a > 0.5) == (t[3] > 0.5)).collect()
}

/// Pixel gradient of the image loss: (1/N) Σ |r|² + λ (1/N) Σ |D r|², r = pred − target on
/// the pixels `agree` keeps (see [`silhouette_agreement`]) and D the differences between kept
/// neighbours, N the image's pixels; returns the loss and writes the gradient per pixel.
pub fn image_loss(
    pred: &[[f32; 3]],
    target: &[[f32; 4]],
    agree: &[bool],
    w: usize,
    h: usize,
    grad: &mut Vec<[f32; 3]>,
) -> f64 {
    let n = w * h;
    grad.clear();
    grad.resize(n, [0.0; 3]);
    let r: Vec<[f32; 3]> =
        (0..n).map(|p| if agree[p] { std::array::from_fn(|c| pred[p][c] - target[p][c]) } else { [0.0; 3] }).collect();
    let count = n as f32;
    let mut loss = 0.0f64;
    for p in 0..n {
        for c in 0..3 {
            loss += (r[p][c] * r[p][c]) as f64;
            grad[p][c] += 2.0 * r[p][c] / count;
        }
    }
    let lam = GRAD_WEIGHT;
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            for (q, ok) in [(p + 1, x + 1 < w), (p + w, y + 1 < h)] {
                // Differences only between pixels both kept.
                if !ok || !agree[p] || !agree[q] {
                    continue;
                }
                for c in 0..3 {
                    let d = r[q][c] - r[p][c];
                    loss += (lam * d * d) as f64;
                    let g = 2.0 * lam * d / count;
                    grad[q][c] += g;
                    grad[p][c] -= g;
                }
            }
        }
    }
    loss / count as f64
}

/// Where a student's loss against teacher targets is taken (reference targets are images,
/// so their loss is always in image space: `image` or `exposure`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LossSpace {
    /// Texel MSE of colour / s over every texel on a chart, seen or not (the paper's
    /// protocol): a texel on the back of the hand weighs as much as one the camera sees.
    Texel,
    /// The teacher's texels and the student's rendered through the linear march of the
    /// sample's frame from its camera, compared by [`image_loss`]: texels count by how much
    /// of the picture they make, which is what Table 2 measures.
    Image,
    /// Texel MSE over the chart texels the sample's camera sees ([`seen_texels`]): the
    /// teacher learnt from images, so its colour for a texel its eye cannot see is an
    /// extrapolation no picture checked, and the student should not copy it.
    Seen,
    /// The image loss with each sample's picture scaled by its target's exposure (the 99th
    /// percentile of the target's values inside its silhouette, [`exposure_weight`]) instead
    /// of by the envmap's energy alone. `relit eval` scores every picture after that
    /// scaling, so here a backlit hand counts as much as a sunlit one, where per unit energy
    /// the sunlit hand's highlights outweigh it many times.
    Exposure,
}

impl LossSpace {
    /// `texel`, `image`, `seen` or `exposure`.
    pub fn parse(s: &str) -> Result<LossSpace, InvalidValue> {
        match s {
            "texel" => Ok(LossSpace::Texel),
            "image" => Ok(LossSpace::Image),
            "seen" => Ok(LossSpace::Seen),
            "exposure" => Ok(LossSpace::Exposure),
            _ => Err(InvalidValue::new("loss", "texel, image, seen or exposure", s)),
        }
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(self) -> &'static str {
        match self {
            LossSpace::Texel => "texel",
            LossSpace::Image => "image",
            LossSpace::Seen => "seen",
            LossSpace::Exposure => "exposure",
        }
    }

    /// Whether the loss is taken on pictures (through each sample's march).
    pub fn is_image(self) -> bool {
        matches!(self, LossSpace::Image | LossSpace::Exposure)
    }
}

/// Lowest exposure [`exposure_weight`] divides by, per unit envmap energy: a target this dark
/// (a hand in full shadow) is scaled as if it were this bright, so that its weight stays
/// bounded.
pub const EXPOSURE_FLOOR: f32 = 1e-3;

/// The weight that puts a sample's image loss on `relit eval`'s scale: 1 / p², p the 99th
/// percentile of the target's RGB values over its silhouette (alpha > ½), as
/// [`eval::metrics`](crate::nn::eval::metrics) scales each picture by its reference's, floored at
/// [`EXPOSURE_FLOOR`]. An empty silhouette weighs as the floor.
pub fn exposure_weight(target: &[[f32; 4]]) -> f32 {
    let mut vals: Vec<f32> = target.iter().filter(|p| p[3] > 0.5).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let p = if vals.is_empty() {
        0.0
    } else {
        let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
        *vals.select_nth_unstable_by(k, f32::total_cmp).1
    };
    let p = p.max(EXPOSURE_FLOOR);
    1.0 / (p * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_keeps_pixels_both_silhouettes_cover_or_both_leave() {
        let march = [0.9, 0.9, 0.1, 0.1];
        let target = [[0.0, 0.0, 0.0, 1.0], [0.0; 4], [0.0, 0.0, 0.0, 1.0], [0.0; 4]];
        assert_eq!(silhouette_agreement(&march, &target), [true, false, false, true]);
    }

    /// On a 4×3 image with two disagreeing pixels: their prediction changes neither the loss
    /// nor gets a gradient, and the gradient elsewhere matches central differences.
    #[test]
    fn image_loss_ignores_disagreeing_pixels_and_its_gradient_is_exact() {
        let (w, h) = (4, 3);
        let mut rng = crate::math::Rng::new(0x1a55);
        let pred: Vec<[f32; 3]> = (0..w * h).map(|_| std::array::from_fn(|_| rng.f32())).collect();
        let target: Vec<[f32; 4]> = (0..w * h).map(|_| [rng.f32(), rng.f32(), rng.f32(), 1.0]).collect();
        let mut agree = vec![true; w * h];
        agree[5] = false;
        agree[10] = false;
        let mut grad = Vec::new();
        let base = image_loss(&pred, &target, &agree, w, h, &mut grad);
        assert!(base > 0.0);
        for p in [5, 10] {
            assert_eq!(grad[p], [0.0; 3], "pixel {p} gets no gradient");
            let mut moved = pred.clone();
            moved[p] = [9.0; 3];
            let mut g2 = Vec::new();
            assert_eq!(image_loss(&moved, &target, &agree, w, h, &mut g2), base, "pixel {p} moves the loss");
        }
        let eps = 1e-3f32;
        for p in [0, 3, 6, 11] {
            for c in 0..3 {
                let (mut up, mut down) = (pred.clone(), pred.clone());
                up[p][c] += eps;
                down[p][c] -= eps;
                let mut g = Vec::new();
                let fd = (image_loss(&up, &target, &agree, w, h, &mut g)
                    - image_loss(&down, &target, &agree, w, h, &mut g))
                    / (2.0 * eps as f64);
                assert!(
                    (fd - grad[p][c] as f64).abs() < 1e-3 * (1.0 + fd.abs()),
                    "pixel {p} ch {c}: {fd} vs {}",
                    grad[p][c]
                );
            }
        }
    }

    /// The exposure weight reads only the silhouette, puts an image and the same image k×
    /// brighter on one scale (the loss of prediction and target both × k is unchanged), and
    /// floors a dark target.
    #[test]
    fn exposure_weight_is_the_metric_scale() {
        let (w, h) = (20, 10);
        let target: Vec<[f32; 4]> = (0..w * h)
            .map(|p| {
                let v = 0.01 * (p % 100) as f32;
                // Outside the silhouette the values are far brighter: they must not count.
                if p < 100 {
                    [v, v, v, 1.0]
                } else {
                    [50.0, 50.0, 50.0, 0.0]
                }
            })
            .collect();
        // Inside: 0.00 .. 0.99, each thrice; the 99th percentile of 300 values is 0.99.
        let wt = exposure_weight(&target);
        assert!((wt - 1.0 / (0.99f32 * 0.99)).abs() < 1e-3, "{wt}");
        let pred: Vec<[f32; 3]> = target.iter().map(|p| [p[0] * 1.1, p[1] * 0.9, p[2] + 0.02]).collect();
        let agree =
            silhouette_agreement(&vec![1.0; 100].into_iter().chain(vec![0.0; 100]).collect::<Vec<_>>(), &target);
        let mut g = Vec::new();
        let base = wt as f64 * image_loss(&pred, &target, &agree, w, h, &mut g);
        for k in [0.01f32, 7.0, 300.0] {
            let tk: Vec<[f32; 4]> = target.iter().map(|p| [p[0] * k, p[1] * k, p[2] * k, p[3]]).collect();
            let pk: Vec<[f32; 3]> = pred.iter().map(|p| p.map(|v| v * k)).collect();
            let lk = exposure_weight(&tk) as f64 * image_loss(&pk, &tk, &agree, w, h, &mut g);
            assert!((lk / base - 1.0).abs() < 1e-3, "k {k}: {lk} vs {base}");
        }
        let dark: Vec<[f32; 4]> = target.iter().map(|p| [0.0, 0.0, 0.0, p[3]]).collect();
        assert_eq!(exposure_weight(&dark), 1.0 / (EXPOSURE_FLOOR * EXPOSURE_FLOOR));
        let empty: Vec<[f32; 4]> = target.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
        assert_eq!(exposure_weight(&empty), 1.0 / (EXPOSURE_FLOOR * EXPOSURE_FLOOR));
        assert_eq!(LossSpace::parse("exposure"), Ok(LossSpace::Exposure));
        assert!(LossSpace::parse("exposed").unwrap_err().to_string().contains("exposure"));
    }
}
