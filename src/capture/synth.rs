//! Writing captures: the light-stage (OLAT) capture and ground truth under envmaps, rendered
//! by the reference renderer. Resumable: the manifest is written first; every (frame, camera)
//! image whose image and mask files exist is skipped (they are written atomically, mask
//! first, so a file under its final name is complete); each image's random seed depends only
//! on (seed, frame, camera), so a resumed capture is byte-identical to an uninterrupted one.

use super::format::{
    image_name, mask_name, CaptureError, FrameEntry, HandPose, Kind, Lit, Manifest, RenderParams, SubjectRef, FORMAT,
    MANIFEST, VERSION,
};
use super::reference::{EnvSampler, Light, RefScene, Renderer, Settings};
use super::rig::{self, RigSpec};
use super::sequence::{self, Split};
use crate::envmap::sets::EnvEntry;
use crate::math::{Rng, Side};
use crate::mvp::march::Image;
use crate::subject::Subject;
use glam::Vec3;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// What a light-stage capture holds.
#[derive(Clone, Debug)]
pub struct OlatSpec {
    pub rig: RigSpec,
    pub sides: Vec<Side>,
    pub segments: usize,
    pub frames_per_segment: usize,
    pub group_size: usize,
    pub render: RenderParams,
    pub seed: u64,
}

impl Default for OlatSpec {
    /// The default capture: 460 lights, 12 cameras at 128², 120 frames (20 segments of 6,
    /// every third frame fully lit, every fifth segment held out), 16 spp, 1 bounce.
    fn default() -> Self {
        OlatSpec {
            rig: RigSpec { cameras: 12, ..RigSpec::default() },
            sides: vec![Side::Right],
            segments: 20,
            frames_per_segment: 6,
            group_size: 5,
            render: RenderParams { spp: 16, bounces: 1, seed: 1, light_samples: 16 },
            seed: 1,
        }
    }
}

fn subject_ref(subject: &Subject) -> SubjectRef {
    SubjectRef { name: subject.name.clone(), sha256: subject.content_hash() }
}

/// The manifest of a light-stage capture: frames lit by groups of neighbouring lights in a
/// seeded order, every third frame fully lit (as a real stage interleaves tracking frames).
pub fn olat_manifest(subject: &Subject, spec: &OlatSpec) -> Manifest {
    let lights = rig::dome(&spec.rig);
    let groups = rig::groups(&lights, spec.group_size);
    let cameras = rig::cameras(&spec.rig);
    let seq = sequence::generate(subject, &spec.sides, spec.segments, spec.frames_per_segment, spec.seed);
    let mut order: Vec<u32> = (0..groups.len() as u32).collect();
    let mut rng = Rng::new(spec.seed ^ 0x6A0);
    for i in (1..order.len()).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let mut next = 0usize;
    let frames = seq
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let lit = if i % 3 == 2 || groups.is_empty() {
                Lit::Full { scale: spec.group_size as f32 / lights.len().max(1) as f32 }
            } else {
                let g = order[next % order.len()];
                next += 1;
                Lit::Group { group: g, lights: groups[g as usize].clone() }
            };
            FrameEntry {
                index: i,
                segment: f.segment,
                split: f.split,
                hands: f.hands.iter().map(HandPose::from_scene).collect(),
                lit,
            }
        })
        .collect();
    Manifest {
        format: FORMAT.into(),
        version: VERSION,
        kind: Kind::Olat,
        subject: subject_ref(subject),
        render: spec.render,
        lights,
        groups,
        cameras,
        envmaps: Vec::new(),
        frames,
    }
}

/// Ground truth under envmaps: the held-out (test-split) poses of the sequence `spec` would
/// generate, × `envmaps`, × the rig's cameras.
pub fn envgt_manifest(subject: &Subject, spec: &OlatSpec, poses: usize, envmaps: Vec<EnvEntry>) -> Manifest {
    let seq = sequence::generate(subject, &spec.sides, spec.segments, spec.frames_per_segment, spec.seed);
    let test: Vec<_> = seq.iter().filter(|f| f.split == Split::Test).take(poses).collect();
    let mut frames = Vec::new();
    for f in &test {
        for e in 0..envmaps.len() {
            frames.push(FrameEntry {
                index: frames.len(),
                segment: f.segment,
                split: Split::Test,
                hands: f.hands.iter().map(HandPose::from_scene).collect(),
                lit: Lit::Env { envmap: e as u32 },
            });
        }
    }
    Manifest {
        format: FORMAT.into(),
        version: VERSION,
        kind: Kind::Envgt,
        subject: subject_ref(subject),
        render: spec.render,
        lights: Vec::new(),
        groups: Vec::new(),
        cameras: rig::cameras(&spec.rig),
        envmaps,
        frames,
    }
}

#[derive(Clone, Copy, Debug, Default)]
pub struct SynthOptions {
    pub progress: bool,
    /// Stop after rendering this many images (to test resumption).
    pub max_images: Option<usize>,
    /// Render only frames f with f % n == i (a bulk job split over n workers).
    pub shard: Option<(usize, usize)>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SynthReport {
    pub rendered: usize,
    pub skipped: usize,
    pub seconds: f64,
    pub samples: u64,
}

/// Lights of one frame.
fn frame_lights(
    m: &Manifest,
    f: &FrameEntry,
    envs: &mut Vec<Option<Arc<EnvSampler>>>,
) -> Result<Vec<Light>, CaptureError> {
    let point = |k: u32, scale: f32| {
        let l = &m.lights[k as usize];
        Light::Point { position: Vec3::from_array(l.position), intensity: l.intensity.map(|i| i * scale) }
    };
    Ok(match &f.lit {
        Lit::Group { lights, .. } => lights.iter().map(|&k| point(k, 1.0)).collect(),
        Lit::Full { scale } => (0..m.lights.len() as u32).map(|k| point(k, *scale)).collect(),
        Lit::Env { envmap } => {
            let e = envmap.to_owned() as usize;
            if envs.len() < m.envmaps.len() {
                envs.resize(m.envmaps.len(), None);
            }
            if envs[e].is_none() {
                let (env, _) = crate::envmap::sets::from_spec(&m.envmaps[e].spec).map_err(|err| {
                    CaptureError::Manifest { field: format!("envmaps[{e}].spec"), msg: err.to_string() }
                })?;
                envs[e] = Some(Arc::new(EnvSampler::new(env)));
            }
            vec![Light::Env(envs[e].clone().expect("loaded"))]
        }
    })
}

fn write_mask(path: &Path, img: &Image) -> Result<(), CaptureError> {
    use image::ImageEncoder;
    let px: Vec<u8> = img.rgba.iter().map(|p| (p[3].clamp(0.0, 1.0) * 255.0 + 0.5) as u8).collect();
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf)
        .write_image(&px, img.width as u32, img.height as u32, image::ExtendedColorType::L8)
        .map_err(|e| CaptureError::Image { path: path.into(), msg: e.to_string() })?;
    crate::encode::write_atomic(path, &buf).map_err(|source| CaptureError::Io { path: path.into(), source })
}

/// Render every missing image of `manifest` into `dir`.
pub fn synth(
    dir: &Path,
    manifest: &Manifest,
    subject: &Subject,
    opts: SynthOptions,
) -> Result<SynthReport, CaptureError> {
    manifest.validate()?;
    if manifest.subject.sha256 != subject.content_hash() {
        return Err(CaptureError::Manifest {
            field: "subject.sha256".into(),
            msg: "does not match the subject being rendered".into(),
        });
    }
    let io = |p: &Path| {
        let path = p.to_path_buf();
        move |source| CaptureError::Io { path, source }
    };
    for sub in ["", "images", "masks"] {
        let p = dir.join(sub);
        std::fs::create_dir_all(&p).map_err(io(&p))?;
    }
    let bytes = serde_json::to_vec_pretty(manifest).expect("manifest serialises");
    let mpath = dir.join(MANIFEST);
    match std::fs::read(&mpath) {
        Ok(old) if old != bytes => return Err(CaptureError::Mismatch { dir: dir.into() }),
        Ok(_) => {}
        Err(_) => crate::encode::write_atomic(&mpath, &bytes).map_err(io(&mpath))?,
    }
    let cams: Vec<_> = manifest.cameras.iter().map(|c| c.camera().expect("validated")).collect();
    let total = manifest.images();
    let pb = indicatif::ProgressBar::new(total as u64);
    if opts.progress {
        pb.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} images, {elapsed} elapsed, eta {eta}")
                .expect("template"),
        );
    } else {
        pb.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let t0 = Instant::now();
    let mut rep = SynthReport::default();
    let mut envs = Vec::new();
    let mut img = Image::default();
    for f in &manifest.frames {
        if let Some((i, n)) = opts.shard {
            if f.index % n != i {
                pb.inc(cams.len() as u64);
                continue;
            }
        }
        let todo: Vec<usize> = (0..cams.len())
            .filter(|&c| !(dir.join(image_name(f.index, c)).is_file() && dir.join(mask_name(f.index, c)).is_file()))
            .collect();
        rep.skipped += cams.len() - todo.len();
        pb.inc((cams.len() - todo.len()) as u64);
        if todo.is_empty() {
            continue;
        }
        let hands: Vec<_> = f
            .hands
            .iter()
            .map(|h| {
                let s = h.to_scene();
                let model = subject.hand(s.side).ok_or_else(|| CaptureError::Manifest {
                    field: format!("frames[{}].hands", f.index),
                    msg: format!("subject has no {} hand", s.side.name()),
                })?;
                Ok((Arc::new(model.clone()), s.pose))
            })
            .collect::<Result<_, CaptureError>>()?;
        let scene = RefScene::new(&hands);
        let lights = frame_lights(manifest, f, &mut envs)?;
        for c in todo {
            if opts.max_images.is_some_and(|m| rep.rendered >= m) {
                pb.abandon();
                rep.seconds = t0.elapsed().as_secs_f64();
                return Ok(rep);
            }
            let r = &manifest.render;
            let seed = r.seed ^ ((f.index as u64) << 20 | c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let settings = Settings {
                spp: r.spp,
                bounces: r.bounces,
                seed,
                light_samples: matches!(f.lit, Lit::Full { .. }).then_some(r.light_samples),
                ..Settings::default()
            };
            Renderer { scene: &scene, lights: &lights, settings }.render(&cams[c], &mut img);
            write_mask(&dir.join(mask_name(f.index, c)), &img)?;
            let ipath = dir.join(image_name(f.index, c));
            crate::encode::write_exr(&ipath, &img)
                .map_err(|e| CaptureError::Image { path: ipath.clone(), msg: e.to_string() })?;
            rep.rendered += 1;
            rep.samples += (cams[c].width * cams[c].height) as u64 * r.spp as u64;
            pb.inc(1);
        }
    }
    pb.finish();
    rep.seconds = t0.elapsed().as_secs_f64();
    Ok(rep)
}
