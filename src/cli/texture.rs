//! `relit bench texture`: texture delivery's picture against ground truth and against the
//! frame, on every pose preset, and the atlas texels that disagree most with the frame.
//!
//! A texture session sends each hand's relit UV map and the client draws the posed coarse
//! mesh with it ([`crate::frame::raster`] is that draw on the CPU). For each pose preset ×
//! camera × held-out envmap this renders the texture (shipped student, default knobs), draws
//! it, renders the frame of the same view and the path-traced truth, and scores the draw and
//! the frame against the truth and the draw against the frame. Every surface texel seen in a
//! view is also compared with the frame's pixel at its point of the surface: the worst 0.1 %
//! of texels, with their part and place on the chart, are where the texture shows what the
//! frame does not. `--out` also writes close-ups (fingertips, a fist's knuckles, a pinch, two
//! hands overlapping), the draw above the frame.

use crate::camera::Camera;
use crate::capture::reference::{EnvSampler, Light, RefScene, Renderer as PathTracer, Settings};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::frame::raster::{raster_seen, Seen, Textured};
use crate::frame::{Backend, ColourModel, FrameInput, Knobs, Output, Prepared, Renderer, SceneHand};
use crate::math::Side;
use crate::mvp::march::Image;
use crate::nn::eval::{metrics, Metrics};
use crate::subject::mesh::Posed;
use crate::subject::pose::{Pose, PRESETS};
use crate::subject::procedural::PART_NAMES;
use crate::subject::{Subject, Tier};
use anyhow::{Context, Result};
use glam::Vec3A;
use std::fmt::Write as _;
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct TextureArgs {
    /// Held-out procedural envmaps per view.
    #[arg(long, default_value_t = 2)]
    pub envmaps: usize,
    /// Image side in pixels.
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    /// Path-tracer samples per pixel for the truth.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Where to write texture.md, texture.json and the close-up sheets (fingertips.png,
    /// knuckles.png, pinch.png, two_hands.png).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

/// One pose's scores, means over its views (MSE×10³ on the frame's peak-normalised scale).
#[derive(serde::Serialize, Debug, Clone)]
struct PoseRow {
    pose: String,
    views: usize,
    texture_vs_gt: f64,
    frame_vs_gt: f64,
    texture_vs_frame: f64,
}

/// A texel of the atlas and how far it is from the frame where it is seen.
#[derive(serde::Serialize, Debug, Clone)]
struct TexelRow {
    x: usize,
    y: usize,
    part: String,
    /// Place on the part's chart: u around, v along (0 and 1 the cap poles).
    u: f32,
    v: f32,
    /// Mean |luminance − the frame's| over the views that see it, over the view's mean.
    error: f32,
    views: u32,
}

const CAMERAS: [&str; 3] = ["front", "three-quarter", "side"];

pub fn run(a: &TextureArgs) -> Result<()> {
    if a.envmaps == 0 || a.spp == 0 || !(32..=1024).contains(&a.size) {
        anyhow::bail!(
            "`envmaps` and `spp` must be > 0 and `size` in 32..=1024, got {}, {}, {}",
            a.envmaps,
            a.spp,
            a.size
        );
    }
    let subject = Arc::new(Subject::default_subject());
    let prepared = Arc::new(Prepared::new(subject.clone(), Tier::Lite));
    let student = crate::nn::shipped::student(&prepared).context("the shipped student")?;
    let mut r = Renderer::new(prepared.clone(), Knobs::default());
    r.model = Some(student as Arc<dyn ColourModel>);
    let (_, test) = crate::envmap::sets::train_test(1, 0, a.envmaps);
    let hand = &subject.hands[0];
    let table = &prepared.hands[0].table;
    let charts = crate::subject::gltf::chart_rects(&hand.coarse);
    let part = vertex_parts(&hand.coarse);
    let s = a.size as usize;
    let mut texel_err = vec![(0.0f64, 0u32); table.res * table.res];
    let mut rows = Vec::new();
    let mut texture = Vec::new();
    let (mut seen, mut pixels) = (Vec::new(), Vec::new());
    for pose_name in PRESETS {
        let pose = Pose::preset(pose_name, Side::Right)?;
        let scene = crate::frame::scene::arrange(&subject, &[(Side::Right, pose.clone())], 0.0);
        let (mut tg, mut fg, mut tf) = (Vec::new(), Vec::new(), Vec::new());
        for (k, e) in test.iter().enumerate() {
            let (env, _) = crate::envmap::sets::from_spec(&e.spec)?;
            let grid =
                LightGrid::from_envmap(&env, prepared.spec.env[0], prepared.spec.env[1], 0.0, r.knobs().spec_sub);
            let sgrid = ShadingGrid::new(&grid);
            for (c, camera) in CAMERAS.iter().enumerate() {
                let cam = crate::frame::scene::camera_preset(camera, &subject, &scene, a.size, a.size)?;
                let view = FrameInput::single(&scene, &grid, &sgrid, &cam);
                let draw = draw_texture(&mut r, &view, &charts, &mut texture, Some(&mut seen))?;
                r.render_with_eye(&scene, &grid, &sgrid, &cam, cam.position())?;
                let frame = r.image.clone();
                let gt = ground_truth(&subject, &scene, &env, &cam, a.spp, (k * CAMERAS.len() + c) as u64);
                tg.push(compare(&draw, &gt, s));
                fg.push(compare(&frame, &gt, s));
                tf.push(compare(&draw, &frame, s));
                texels_against_frame(&r, &prepared, &texture[0], &draw, &frame, &cam, &mut texel_err);
                pixels_against_frame(&draw, &frame, &seen, &[&hand.coarse], &charts, &mut pixels);
            }
        }
        let mean = |m: &[Option<Metrics>]| {
            let v: Vec<f64> = m.iter().flatten().map(|m| m.mse * 1e3).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        rows.push(PoseRow {
            pose: pose_name.into(),
            views: tg.len(),
            texture_vs_gt: mean(&tg),
            frame_vs_gt: mean(&fg),
            texture_vs_frame: mean(&tf),
        });
    }
    let mut texels: Vec<TexelRow> = (0..texel_err.len())
        .filter(|&i| table.surface[i] && texel_err[i].1 >= 2)
        .map(|i| {
            let (x, y) = (i % table.res, i / table.res);
            let t = hand.coarse.triangles[table.tri[i] as usize];
            let ch = charts[t[0] as usize];
            let uv = [(x as f32 + 0.5) / table.res as f32, (y as f32 + 0.5) / table.res as f32];
            TexelRow {
                x,
                y,
                part: PART_NAMES.get(part[t[0] as usize] as usize).unwrap_or(&"?").to_string(),
                u: (uv[0] - ch[0]) / (ch[2] - ch[0]),
                v: (uv[1] - ch[1]) / (ch[3] - ch[1]),
                error: (texel_err[i].0 / texel_err[i].1 as f64) as f32,
                views: texel_err[i].1,
            }
        })
        .collect();
    texels.sort_by(|p, q| q.error.total_cmp(&p.error));
    let seen = texels.len();
    let worst: Vec<TexelRow> = texels.iter().take(seen.div_ceil(1000)).cloned().collect();
    pixels.sort_by(|p, q| q.error.total_cmp(&p.error));
    let mut report = report(a, &rows, &worst, &texels);
    report.push_str(&pixel_report("The draw's pixels the frame covers", 0.001, &pixels));
    let mut sheets = Vec::new();
    for c in close_ups(&subject, &part, 256)? {
        let (sheet, mut close) = close_up_sheet(&mut r, &c, &charts)?;
        close.sort_by(|p, q| q.error.total_cmp(&p.error));
        report.push_str(&pixel_report(&format!("{} ({}, 256²)", c.what, c.file), 0.01, &close));
        sheets.push((c.file, sheet));
    }
    print!("{report}");
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)?;
        crate::encode::write_atomic(&dir.join("texture.md"), report.as_bytes())?;
        let json = serde_json::to_string_pretty(&serde_json::json!({ "poses": rows, "worst_texels": worst }))?;
        crate::encode::write_atomic(&dir.join("texture.json"), json.as_bytes())?;
        for (file, sheet) in &sheets {
            crate::encode::write_atomic(&dir.join(file), sheet)?;
        }
        let files: Vec<&str> = sheets.iter().map(|s| s.0).collect();
        println!("wrote {}, texture.json and {}", dir.join("texture.md").display(), files.join(", "));
    }
    Ok(())
}

fn report(a: &TextureArgs, rows: &[PoseRow], worst: &[TexelRow], texels: &[TexelRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Texture delivery against the truth and the frame: `relit bench texture --envmaps {} --size {} --spp {}`, lite, the shipped student at default knobs, right hand, cameras {}; MSE×10³ (peak-normalised), means over each pose's views.\n",
        a.envmaps,
        a.size,
        a.spp,
        CAMERAS.join(", ")
    );
    let _ = writeln!(s, "| pose | views | texture vs GT | frame vs GT | texture vs frame |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.2} | {:.2} |",
            r.pose, r.views, r.texture_vs_gt, r.frame_vs_gt, r.texture_vs_frame
        );
    }
    let n = texels.len().max(1) as f32;
    let median = texels.get(texels.len() / 2).map_or(0.0, |t| t.error);
    let poles = worst.iter().filter(|t| t.v < 0.05 || t.v > 0.95).count();
    let _ = writeln!(
        s,
        "\nAtlas texels seen in two views or more: {}; their error against the frame (mean |luminance − the frame's| at the texel's point, over the view's mean luminance): median {:.3}, mean {:.3}. The worst 0.1 % ({} texels, {} of them within 5 % of a cap pole):\n",
        texels.len(),
        median,
        texels.iter().map(|t| t.error).sum::<f32>() / n,
        worst.len(),
        poles
    );
    let _ = writeln!(s, "| texel (x, y) | part | chart u | chart v | error | views |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for t in worst {
        let _ =
            writeln!(s, "| ({}, {}) | {} | {:.2} | {:.2} | {:.3} | {} |", t.x, t.y, t.part, t.u, t.v, t.error, t.views);
    }
    s
}

/// One line on `pixels` (sorted worst first): their error, and where the worst `share` of
/// them look on the atlas: what bilinear lookups between texels show (poles, seams).
fn pixel_report(what: &str, share: f64, pixels: &[Pixel]) -> String {
    let tail = &pixels[..((pixels.len() as f64 * share).ceil() as usize).min(pixels.len())];
    let at = |f: &dyn Fn(&Pixel) -> bool| tail.iter().filter(|p| f(p)).count();
    let mut parts: Vec<(&str, usize)> =
        PART_NAMES.iter().map(|&n| (n, tail.iter().filter(|p| p.part == n).count())).filter(|p| p.1 > 0).collect();
    parts.sort_by_key(|p| std::cmp::Reverse(p.1));
    format!(
        "\n{what}: {}; their error against the frame, as above: median {:.3}, mean {:.3}, max {:.3}. The worst {} % ({} pixels): {} within 5 % of a cap pole, {} within 3 % of a chart's wrap-around seam; by part: {}.\n",
        pixels.len(),
        pixels.get(pixels.len() / 2).map_or(0.0, |p| p.error),
        pixels.iter().map(|p| p.error).sum::<f32>() / pixels.len().max(1) as f32,
        pixels.first().map_or(0.0, |p| p.error),
        share * 100.0,
        tail.len(),
        at(&|p| p.v < 0.05 || p.v > 0.95),
        at(&|p| p.u < 0.03 || p.u > 0.97),
        parts.iter().map(|(n, c)| format!("{n} {c}")).collect::<Vec<_>>().join(", ")
    )
}

/// A pixel of a draw: its error against the frame and where on the atlas it looks.
struct Pixel {
    error: f32,
    part: &'static str,
    u: f32,
    v: f32,
}

/// Add every pixel of `draw` that the frame covers (alpha > 0.9): |its luminance − the
/// frame's| over the frame's mean, and the part and chart place it shows.
fn pixels_against_frame(
    draw: &Image,
    frame: &Image,
    seen: &[Option<Seen>],
    meshes: &[&crate::subject::mesh::Mesh],
    charts: &[[f32; 4]],
    out: &mut Vec<Pixel>,
) {
    let on: Vec<f32> = frame.rgba.iter().filter(|p| p[3] > 0.5).map(|p| lum([p[0], p[1], p[2]]) / p[3]).collect();
    let mean = on.iter().sum::<f32>() / on.len().max(1) as f32;
    if mean <= 0.0 {
        return;
    }
    for (i, s) in seen.iter().enumerate() {
        let (Some(s), f, d) = (s, frame.rgba[i], draw.rgba[i]) else { continue };
        if f[3] < 0.9 {
            continue;
        }
        let mesh = meshes[s.mesh];
        let t = mesh.triangles[s.tri as usize];
        let ch = charts[t[0] as usize];
        out.push(Pixel {
            error: (lum([d[0], d[1], d[2]]) - lum([f[0], f[1], f[2]]) / f[3]).abs() / mean,
            part: PART_NAMES.get(mesh.tri_part[s.tri as usize] as usize).copied().unwrap_or("?"),
            u: (s.uv[0] - ch[0]) / (ch[2] - ch[0]),
            v: (s.uv[1] - ch[1]) / (ch[3] - ch[1]),
        });
    }
}

/// Each vertex's part (the part of a triangle that uses it).
fn vertex_parts(mesh: &crate::subject::mesh::Mesh) -> Vec<u8> {
    let mut part = vec![u8::MAX; mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            part[v as usize] = mesh.tri_part[t];
        }
    }
    part
}

/// Render the textures of `view`'s scene (every hand), fill each as texture sessions do and
/// draw the posed coarse meshes with them from `view`'s camera (the client's draw); `seen`
/// gets what each pixel shows (the mesh is the scene hand's index).
fn draw_texture(
    r: &mut Renderer,
    view: &FrameInput,
    charts: &[[f32; 4]],
    textures: &mut Vec<Vec<[f32; 3]>>,
    seen: Option<&mut Vec<Option<Seen>>>,
) -> Result<Image> {
    Backend::render(r, &FrameInput { output: Output::Textures, ..*view })?;
    let cam = &view.views[0];
    let prepared = r.prepared.clone();
    let idx = prepared.hand_indices(view.scene)?;
    textures.resize(idx.len(), Vec::new());
    let mut texels = Vec::new();
    for (k, &i) in idx.iter().enumerate() {
        Backend::read_texture(r, k, &mut texels)?;
        textures[k].clear();
        textures[k].extend(prepared.hands[i].table.source.iter().map(|&t| texels[t as usize]));
    }
    let meshes: Vec<Textured> = idx
        .iter()
        .zip(textures.iter())
        .map(|(&i, texture)| Textured {
            mesh: &prepared.subject.hands[i].coarse,
            posed: r.posed(i),
            charts,
            texture,
            res: prepared.hands[i].table.res,
        })
        .collect();
    let mut img = Image::default();
    raster_seen(&meshes, cam, &mut img, seen);
    Ok(img)
}

/// The path-traced truth of `scene` under `env` (one bounce).
fn ground_truth(
    subject: &Subject,
    scene: &[SceneHand],
    env: &crate::envmap::Envmap,
    cam: &Camera,
    spp: u32,
    seed: u64,
) -> Image {
    let hands: Vec<_> = scene
        .iter()
        .map(|h| (Arc::new(subject.hand(h.side).expect("a scene hand's side").clone()), h.pose.clone()))
        .collect();
    let rs = RefScene::new(&hands);
    let lights = [Light::Env(Arc::new(EnvSampler::new(env.clone())))];
    let settings = Settings { spp, bounces: 1, seed: 0x7e7 + seed, ..Settings::default() };
    let mut img = Image::default();
    PathTracer { scene: &rs, lights: &lights, settings }.render(cam, &mut img);
    img
}

/// `img` against `reference` where both cover the pixel.
fn compare(img: &Image, reference: &Image, s: usize) -> Option<Metrics> {
    let mask: Vec<bool> = (0..s * s).map(|p| reference.rgba[p][3] > 0.5 && img.rgba[p][3] > 0.5).collect();
    let rgb = |i: &Image| i.rgba.iter().map(|p| [p[0], p[1], p[2]]).collect::<Vec<_>>();
    metrics(&rgb(img), &rgb(reference), &mask, s, s)
}

fn lum(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// Add, for every surface texel of hand 0 whose point the draw shows (the draw's depth there
/// within 0.5 mm of the point's: the same mesh) and the frame covers, |its luminance − the
/// frame pixel's| over the frame's mean.
fn texels_against_frame(
    r: &Renderer,
    prepared: &Prepared,
    texture: &[[f32; 3]],
    draw: &Image,
    frame: &Image,
    cam: &Camera,
    acc: &mut [(f64, u32)],
) {
    let table = &prepared.hands[0].table;
    let mesh = &prepared.subject.hands[0].coarse;
    let posed = r.posed(0);
    let on: Vec<f32> = frame.rgba.iter().filter(|p| p[3] > 0.5).map(|p| lum([p[0], p[1], p[2]]) / p[3]).collect();
    let mean = on.iter().sum::<f32>() / on.len().max(1) as f32;
    if mean <= 0.0 {
        return;
    }
    for i in 0..table.surface.len() {
        if !table.surface[i] {
            continue;
        }
        let t = mesh.triangles[table.tri[i] as usize];
        let b = table.bary[i];
        let p: Vec3A = (0..3).map(|k| posed.positions[t[k] as usize] * b[k]).sum();
        let Some((x, y, z)) = cam.project(p) else { continue };
        if x < 0.0 || y < 0.0 || x >= frame.width as f32 || y >= frame.height as f32 {
            continue;
        }
        let px = y as usize * frame.width + x as usize;
        let f = frame.rgba[px];
        if f[3] < 0.9 || (draw.depth[px] - z).abs() > 5e-4 {
            continue;
        }
        let e = (lum(texture[i]) - lum([f[0], f[1], f[2]]) / f[3]).abs() / mean;
        acc[i].0 += e as f64;
        acc[i].1 += 1;
    }
}

/// One close-up sheet: its file, what it shows, the scene and the cameras (a column each).
struct CloseUp {
    file: &'static str,
    what: &'static str,
    scene: Vec<SceneHand>,
    cams: Vec<Camera>,
}

/// The tip of `part` on a posed right hand (its chart's top row: the cap pole) and the mean
/// of the part's vertices.
fn tip_and_centre(mesh: &crate::subject::mesh::Mesh, posed: &Posed, part: &[u8], name: &str) -> (Vec3A, Vec3A) {
    let p = PART_NAMES.iter().position(|n| *n == name).expect("a part") as u8;
    let verts: Vec<usize> = (0..mesh.positions.len()).filter(|&v| part[v] == p).collect();
    let top = verts.iter().map(|&v| mesh.uvs[v].y).fold(f32::MIN, f32::max);
    let tip: Vec<Vec3A> = verts.iter().filter(|&&v| mesh.uvs[v].y > top - 1e-4).map(|&v| posed.positions[v]).collect();
    let tip = tip.iter().copied().sum::<Vec3A>() / tip.len() as f32;
    let centre = verts.iter().map(|&v| posed.positions[v]).sum::<Vec3A>() / verts.len() as f32;
    (tip, centre)
}

/// The base of `part` on a posed right hand: the mean of its vertices in the lowest 15 % of
/// its chart's rows (a finger's chart runs from its base to its tip).
fn part_base(mesh: &crate::subject::mesh::Mesh, posed: &Posed, part: &[u8], name: &str) -> Vec3A {
    let p = PART_NAMES.iter().position(|n| *n == name).expect("a part") as u8;
    let verts: Vec<usize> = (0..mesh.positions.len()).filter(|&v| part[v] == p).collect();
    let (lo, hi) = verts.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(mesh.uvs[v].y), b.max(mesh.uvs[v].y)));
    let base: Vec<Vec3A> =
        verts.iter().filter(|&&v| mesh.uvs[v].y <= lo + 0.15 * (hi - lo)).map(|&v| posed.positions[v]).collect();
    base.iter().copied().sum::<Vec3A>() / base.len().max(1) as f32
}

/// A camera at `target + dir · dist` looking at it (30° field of view, `side`² pixels).
fn close_camera(target: Vec3A, dir: Vec3A, dist: f32, side: u32) -> Result<Camera> {
    let dir = dir.normalize();
    let up = if dir.y.abs() > 0.9 { glam::Vec3::Z } else { glam::Vec3::Y };
    Ok(Camera::look_at(glam::Vec3::from(target + dir * dist), target.into(), up, 30.0, side, side)?)
}

/// The close-ups a person looks at (#35): the thumb and index fingertips of the open hand
/// (along each finger and from its side), the knuckles of a fist (from above and from behind),
/// a pinch's touching tips (from two sides), and two hands overlapping (the left behind the
/// right, front and three-quarter views).
fn close_ups(subject: &Subject, part: &[u8], side: u32) -> Result<Vec<CloseUp>> {
    let right = subject.hand(Side::Right).context("a right hand")?;
    let posed = |scene: &[SceneHand]| {
        let mut out = Posed { positions: Vec::new(), normals: Vec::new() };
        crate::subject::mesh::skin(&right.coarse, &scene[0].pose.skinning_matrices(&right.skeleton), &mut out);
        out
    };
    let alone = |pose: &str| -> Result<Vec<SceneHand>> {
        Ok(crate::frame::scene::arrange(subject, &[(Side::Right, Pose::preset(pose, Side::Right)?)], 0.0))
    };
    let mut out = Vec::new();
    // Fingertips.
    let scene = alone("open")?;
    let p = posed(&scene);
    let mut cams = Vec::new();
    for name in ["thumb", "index"] {
        let (tip, centre) = tip_and_centre(&right.coarse, &p, part, name);
        let axis = (tip - centre).normalize();
        let across = axis.cross(Vec3A::Y).normalize_or(Vec3A::X);
        for dir in [axis, axis + across * 0.8 + Vec3A::Z * 0.5] {
            cams.push(close_camera(tip, dir, 0.06, side)?);
        }
    }
    out.push(CloseUp {
        file: "fingertips.png",
        what: "The fingertip close-ups' pixels (open pose, thumb and index, along the finger and from its side)",
        scene,
        cams,
    });
    // A fist's knuckles: the mean of the four fingers' bases (their parts' vertices nearest
    // the palm), seen from above the fist and from behind the hand.
    let scene = alone("fist")?;
    let p = posed(&scene);
    let knuckles = ["index", "middle", "ring", "little"]
        .iter()
        .map(|name| part_base(&right.coarse, &p, part, name))
        .sum::<Vec3A>()
        / 4.0;
    let cams = vec![
        close_camera(knuckles, Vec3A::new(0.0, 1.0, -0.35), 0.14, side)?,
        close_camera(knuckles, Vec3A::new(0.35, 0.45, -1.0), 0.14, side)?,
    ];
    out.push(CloseUp {
        file: "knuckles.png",
        what: "The fist's knuckle close-ups' pixels (from above, from behind)",
        scene,
        cams,
    });
    // A pinch: between the thumb and index tips, from either side of the pair, far enough
    // back to hold both tips.
    let scene = alone("pinch")?;
    let p = posed(&scene);
    let (thumb, _) = tip_and_centre(&right.coarse, &p, part, "thumb");
    let (index, _) = tip_and_centre(&right.coarse, &p, part, "index");
    let mid = (thumb + index) * 0.5;
    let across = (index - thumb).cross(Vec3A::Y).normalize_or(Vec3A::Z);
    let cams = vec![
        close_camera(mid, across + Vec3A::Y * 0.3, 0.09 + 1.5 * (index - thumb).length(), side)?,
        close_camera(mid, -across + Vec3A::Y * 0.3, 0.09 + 1.5 * (index - thumb).length(), side)?,
    ];
    out.push(CloseUp {
        file: "pinch.png",
        what: "The pinch close-ups' pixels (the thumb and index tips, from either side)",
        scene,
        cams,
    });
    // Two hands overlapping: the left hand 4 cm behind the right and drawn across it.
    let hands =
        [(Side::Right, Pose::preset("relaxed", Side::Right)?), (Side::Left, Pose::preset("relaxed", Side::Left)?)];
    let mut scene = crate::frame::scene::arrange(subject, &hands, 0.0);
    for h in &mut scene {
        h.pose.root.translation.x *= 0.35;
        if h.side == Side::Left {
            h.pose.root.translation.z -= 0.04;
        }
    }
    let cams = ["front", "three-quarter"]
        .iter()
        .map(|c| crate::frame::scene::camera_preset(c, subject, &scene, side, side))
        .collect::<Result<Vec<_>, _>>()?;
    out.push(CloseUp {
        file: "two_hands.png",
        what: "The two overlapping hands' pixels (relaxed, the left behind the right; front and three-quarter)",
        scene,
        cams,
    });
    Ok(out)
}

/// A close-up's sheet (a PNG whose columns are its cameras, the texture's draw above the
/// frame, black behind the hands) and its draws' pixels against the frames, under a
/// held-out envmap.
fn close_up_sheet(r: &mut Renderer, c: &CloseUp, charts: &[[f32; 4]]) -> Result<(Vec<u8>, Vec<Pixel>)> {
    let (_, test) = crate::envmap::sets::train_test(1, 0, 1);
    let (env, _) = crate::envmap::sets::from_spec(&test[0].spec)?;
    let prepared = r.prepared.clone();
    let grid = LightGrid::from_envmap(&env, prepared.spec.env[0], prepared.spec.env[1], 0.0, r.knobs().spec_sub);
    let sgrid = ShadingGrid::new(&grid);
    let meshes: Vec<&crate::subject::mesh::Mesh> =
        prepared.hand_indices(&c.scene)?.iter().map(|&i| &prepared.subject.hands[i].coarse).collect();
    let (w, h) = (c.cams[0].width as usize, c.cams[0].height as usize);
    let mut sheet = vec![0u8; c.cams.len() * w * 2 * h * 4];
    let stride = c.cams.len() * w * 4;
    let tm = crate::encode::ToneMap { exposure: 0.0, filmic: true };
    let (mut textures, mut seen, mut pixels) = (Vec::new(), Vec::new(), Vec::new());
    for (col, cam) in c.cams.iter().enumerate() {
        let view = FrameInput::single(&c.scene, &grid, &sgrid, cam);
        let draw = draw_texture(r, &view, charts, &mut textures, Some(&mut seen))?;
        r.render_with_eye(&c.scene, &grid, &sgrid, cam, cam.position())?;
        pixels_against_frame(&draw, &r.image, &seen, &meshes, charts, &mut pixels);
        for (row, img) in [draw, r.image.clone()].iter().enumerate() {
            let mut px = Vec::new();
            crate::encode::tonemap_rgba8(img, tm, &mut px);
            for y in 0..h {
                for x in 0..w {
                    let o = (row * h + y) * stride + (col * w + x) * 4;
                    let q = &px[(y * w + x) * 4..][..4];
                    // Black behind the hand, so the silhouettes read in any viewer.
                    let al = q[3] as u32;
                    for k in 0..3 {
                        sheet[o + k] = (q[k] as u32 * al / 255) as u8;
                    }
                    sheet[o + 3] = 255;
                }
            }
        }
    }
    let png = crate::encode::encode_png_rgba8(c.cams.len() * w, 2 * h, &sheet).map_err(anyhow::Error::msg)?;
    Ok((png, pixels))
}
