//! One posed scene as the networks see it: posed meshes, primitives, an opacity-only march
//! scene (shadows and the linear image map), texel frames and joint inputs per hand; and
//! [`LinearView`], the march of one camera as a sparse linear map from texel colours to pixels.

use super::inputs::{joint_input, texel_frames, TexelFrames, TexelGeom, JOINT_IN};
use crate::camera::Camera;
use crate::error::InvalidValue;
use crate::frame::{fill_march_scene, MarchBuffers, Prepared, SceneHand};
use crate::mvp::march::{march_with, MarchParams, Weights};
use crate::subject::mesh::{skin, Posed};
use rayon::prelude::*;

/// The texel data of every hand of a prepared subject, built once.
pub struct Geoms {
    pub hands: Vec<TexelGeom>,
}

impl Geoms {
    pub fn new(prepared: &Prepared) -> Geoms {
        Geoms {
            hands: prepared
                .hands
                .iter()
                .zip(&prepared.subject.hands)
                .map(|(ht, h)| TexelGeom::new(ht, &h.coarse))
                .collect(),
        }
    }
}

/// One posed scene.
pub struct FrameGeom {
    /// Prepared hand index of each scene hand.
    pub hands: Vec<usize>,
    pub posed: Vec<Posed>,
    pub march: MarchBuffers,
    pub voxel: f32,
    pub frames: Vec<TexelFrames>,
    /// [9][res²] per hand.
    pub joint: Vec<Vec<f32>>,
}

impl FrameGeom {
    pub fn new(prepared: &Prepared, geoms: &Geoms, scene: &[SceneHand]) -> Result<FrameGeom, super::NnError> {
        let mut hands = Vec::new();
        for h in scene {
            let i = prepared
                .hands
                .iter()
                .position(|t| t.side == h.side)
                .ok_or_else(|| InvalidValue::new("hands", "the subject's sides", h.side.name()))?;
            if hands.contains(&i) {
                return Err(InvalidValue::new("hands", "each side once", format!("{} twice", h.side.name())).into());
            }
            hands.push(i);
        }
        let subject = &prepared.subject;
        let mut posed = Vec::with_capacity(scene.len());
        for (h, &i) in scene.iter().zip(&hands) {
            let m = h.pose.skinning_matrices(&subject.hands[i].skeleton);
            let mut p = Posed::default();
            skin(&subject.hands[i].coarse, &m, &mut p);
            posed.push(p);
        }
        let mut march = MarchBuffers::default();
        let refs: Vec<&Posed> = posed.iter().collect();
        let none: Vec<Option<&[[f32; 3]]>> = vec![None; hands.len()];
        let voxel = fill_march_scene(prepared, &hands, &refs, &none, &[], &mut march);
        let n = prepared.spec.uv_res * prepared.spec.uv_res;
        let mut frames = Vec::with_capacity(hands.len());
        let mut joint = Vec::with_capacity(hands.len());
        for (k, (&i, h)) in hands.iter().zip(scene).enumerate() {
            let mut fr = TexelFrames::default();
            texel_frames(
                &geoms.hands[i],
                &prepared.hands[i],
                &subject.hands[i].coarse,
                &posed[k],
                &march.prims[k],
                &mut fr,
            );
            frames.push(fr);
            let mut j = vec![0.0; JOINT_IN * n];
            joint_input(&geoms.hands[i], &h.pose, &mut j);
            joint.push(j);
        }
        Ok(FrameGeom { hands, posed, march, voxel, frames, joint })
    }

    /// Global texel index base of scene hand `k` (hands' texel maps laid end to end).
    pub fn texel_base(&self, k: usize) -> usize {
        k * self.frames[0].pos.len()
    }
}

/// A camera's march of a scene as a linear map: pixel p's premultiplied colour is
/// Σ w · colour[texel] over its entries (texels of all hands, laid end to end). Geometry is
/// fixed, so this is exact for any colour maps (tested against the ordinary march).
#[derive(Default)]
pub struct LinearView {
    pub width: usize,
    pub height: usize,
    pub alpha: Vec<f32>,
    /// Entries of pixel p: `entries[start[p]..start[p + 1]]`.
    pub start: Vec<u32>,
    pub entries: Vec<(u32, f32)>,
}

impl LinearView {
    pub fn build(fg: &FrameGeom, prepared: &Prepared, camera: &Camera, step: f32) -> LinearView {
        let (w, h) = (camera.width as usize, camera.height as usize);
        let params = MarchParams { step: step * fg.voxel, t_min: 1e-3 };
        let n = prepared.spec.uv_res * prepared.spec.uv_res;
        // Voxel → global texel, per hand block of the march scene.
        let per = prepared.hands[0].volumes.per_prim();
        let scene = &fg.march.scene;
        // Per row: alphas, entry counts per pixel, entries.
        type Row = (Vec<f32>, Vec<u32>, Vec<(u32, f32)>);
        let rows: Vec<Row> = (0..h)
            .into_par_iter()
            .map(|y| {
                let mut alpha = Vec::with_capacity(w);
                let mut counts = Vec::with_capacity(w);
                let mut ent = Vec::new();
                let mut raw = Vec::new();
                for x in 0..w {
                    let (o, d) = camera.ray(x as f32 + 0.5, y as f32 + 0.5);
                    raw.clear();
                    let (a, _) = march_with(scene, o, d, &params, &mut Weights { out: &mut raw });
                    alpha.push(a);
                    // Voxels → texels, merged.
                    let before = ent.len();
                    for &(v, wt) in raw.iter() {
                        let v = v as usize;
                        let k = fg.march.offsets.iter().rposition(|&o| o <= v).unwrap_or(0);
                        let local = v - fg.march.offsets[k];
                        let hand = fg.hands[k];
                        debug_assert!(local < prepared.hands[hand].layout.slots.len() * per);
                        let t = prepared.hands[hand].volumes.surface_texel[local] as usize + k * n;
                        ent.push((t as u32, wt));
                    }
                    let px = &mut ent[before..];
                    px.sort_unstable_by_key(|e| e.0);
                    let mut m = before;
                    for j in before..ent.len() {
                        if m > before && ent[m - 1].0 == ent[j].0 {
                            ent[m - 1].1 += ent[j].1;
                        } else {
                            ent[m] = ent[j];
                            m += 1;
                        }
                    }
                    ent.truncate(m);
                    counts.push((m - before) as u32);
                }
                (alpha, counts, ent)
            })
            .collect();
        let mut lv = LinearView { width: w, height: h, ..Default::default() };
        lv.start.push(0);
        for (a, c, e) in rows {
            lv.alpha.extend(a);
            for k in c {
                let last = *lv.start.last().unwrap();
                lv.start.push(last + k);
            }
            lv.entries.extend(e);
        }
        lv
    }

    /// Premultiplied RGB of every pixel for texel colours `colour` (all hands end to end).
    pub fn apply(&self, colour: &[[f32; 3]], out: &mut Vec<[f32; 3]>) {
        out.resize(self.width * self.height, [0.0; 3]);
        out.par_iter_mut().enumerate().for_each(|(p, o)| {
            let mut acc = [0.0f32; 3];
            for &(t, w) in &self.entries[self.start[p] as usize..self.start[p + 1] as usize] {
                let c = colour[t as usize];
                for k in 0..3 {
                    acc[k] += w * c[k];
                }
            }
            *o = acc;
        });
    }

    /// The transpose: texel gradients from pixel gradients (accumulated into `out`).
    pub fn adjoint(&self, pixel: &[[f32; 3]], out: &mut [[f32; 3]]) {
        for p in 0..self.width * self.height {
            let g = pixel[p];
            if g == [0.0; 3] {
                continue;
            }
            for &(t, w) in &self.entries[self.start[p] as usize..self.start[p + 1] as usize] {
                let o = &mut out[t as usize];
                for k in 0..3 {
                    o[k] += w * g[k];
                }
            }
        }
    }
}
