//! `relit bench --device gpu`: the GPU path per stage (timestamp queries around each pass)
//! and per frame (wall time from queueing the inputs to the RGBA8 image back on the host),
//! with the CPU renderer's frame time for the same scene measured in the same run. On a
//! software adapter (llvmpipe) these are correctness runs, not speed: the report says so.

use crate::encode::ToneMap;
use crate::envmap::{procedural, LightGrid};
use crate::features::shading::ShadingGrid;
use crate::frame::scene::{arrange, camera_preset};
use crate::frame::{Backend, BatchFrame, ColourModel, FrameInput, Knobs, Output, Prepared, Renderer};
use crate::gpu::backend::{GpuFrame, Kernels};
use crate::gpu::{AdapterChoice, Gpu, Timer};
use crate::math::Side;
use crate::subject::pose::Pose;
use crate::subject::{Subject, Tier};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

#[derive(Serialize)]
struct Row {
    config: String,
    colour: String,
    /// Median wall time per frame (a batch's frames share one submission: per frame).
    gpu_frame_ms: f64,
    gpu_fps: f64,
    /// Median device time per stage, summed over the frame's passes (ms).
    gpu_stage_ms: BTreeMap<String, f64>,
    cpu_frame_ms: f64,
    cpu_over_gpu: f64,
}

#[derive(Serialize)]
struct Report {
    adapter: String,
    software: bool,
    timestamps: bool,
    size: u32,
    frames: usize,
    rows: Vec<Row>,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(choice: &AdapterChoice, frames: usize, size: u32, json: bool) -> anyhow::Result<()> {
    let gpu = Arc::new(Gpu::new(choice)?);
    let kernels = Arc::new(Kernels::new(&gpu)?);
    let subject = Arc::new(Subject::default_subject());
    let env = procedural::from_name("studio")?;
    let frames = frames.max(3);
    let mut rows = Vec::new();
    let one = arrange(&subject, &[(Side::Right, Pose::preset("relaxed", Side::Right)?)], 0.0);
    let two = arrange(
        &subject,
        &[(Side::Right, Pose::preset("relaxed", Side::Right)?), (Side::Left, Pose::preset("pinch", Side::Left)?)],
        0.0,
    );
    // (tier, label, scene, views, batch)
    let configs: [(Tier, &str, &Vec<crate::frame::SceneHand>, usize, usize); 6] = [
        (Tier::Lite, "lite, one hand", &one, 1, 1),
        (Tier::Lite, "lite, two hands", &two, 1, 1),
        (Tier::Lite, "lite, one hand, stereo", &one, 2, 1),
        (Tier::Lite, "lite, one hand, batch 8", &one, 1, 8),
        (Tier::Paper, "paper, one hand", &one, 1, 1),
        (Tier::Paper, "paper, two hands", &two, 1, 1),
    ];
    let mut prepared: BTreeMap<&str, Arc<Prepared>> = BTreeMap::new();
    for (tier, label, scene, views, batch) in configs {
        let p = prepared.entry(tier.name()).or_insert_with(|| Arc::new(Prepared::new(subject.clone(), tier))).clone();
        let grid = LightGrid::from_envmap(&env, p.spec.env[0], p.spec.env[1], 0.0, Knobs::default().spec_sub);
        let sgrid = ShadingGrid::new(&grid);
        let cam = camera_preset("front", &subject, scene, size, size)?;
        let mut right = cam;
        right.world_from_cam.translation += right.world_from_cam.matrix3.x_axis * 0.064;
        let cams = if views == 2 { vec![cam, right] } else { vec![cam] };
        let eye = if views == 2 { (cam.position() + right.position()) * 0.5 } else { cam.position() };
        let student = crate::nn::shipped::student(&p);
        let colour = if student.is_some() { "student" } else { "physics (no shipped student for this tier)" };
        let mut gf = Vec::new();
        for _ in 0..batch {
            let mut f =
                GpuFrame::new(gpu.clone(), kernels.clone(), p.clone(), Knobs::default(), (size * size) as usize)?;
            f.set_student(student.clone())?;
            gf.push(f);
        }
        let passes = (scene.len() * 6 + 1 + 2 * views) * batch;
        let mut timer = Timer::new(&gpu, passes as u32);
        let n = if tier == Tier::Paper { frames.min(5) } else { frames };
        let mut wall = Vec::new();
        let mut stages: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let input = FrameInput {
            scene,
            grid: &grid,
            sgrid: &sgrid,
            views: &cams,
            eye: Some(eye),
            output: Output::Views,
            tone: ToneMap::default(),
        };
        for it in 0..n + 1 {
            let t0 = Instant::now();
            // Cold caches each frame, as the CPU renderer below: every stage runs. As a GPU
            // worker does: the batch in one submission, its student decodes in one dispatch
            // per layer.
            let mut frames: Vec<BatchFrame<'_, GpuFrame>> = gf
                .iter_mut()
                .map(|f| {
                    f.state.clear_caches();
                    BatchFrame::new(f, input)
                })
                .collect();
            GpuFrame::render_batch_timed(&mut frames, timer.as_mut());
            for f in frames {
                f.result?;
            }
            for f in &gf {
                for v in 0..views {
                    f.read_rgba8_view(v)?;
                }
            }
            let ms = t0.elapsed().as_secs_f64() * 1e3 / batch as f64;
            let times = match &mut timer {
                Some(t) => t.read(&gpu)?,
                None => Vec::new(),
            };
            if it > 0 {
                wall.push(ms);
                let mut sum: BTreeMap<&str, f64> = BTreeMap::new();
                for (name, t) in times {
                    *sum.entry(name).or_default() += t / batch as f64;
                }
                for (name, t) in sum {
                    stages.entry(name.to_string()).or_default().push(t);
                }
            }
        }
        // The CPU renderer on the same scene, cold caches each frame (stereo: the second
        // view reuses the features, as the service does).
        let mut r = Renderer::new(p.clone(), Knobs::default());
        r.model = student.clone().map(|m| m as Arc<dyn ColourModel>);
        let mut cpu = Vec::new();
        for it in 0..n + 1 {
            let t0 = Instant::now();
            for _ in 0..batch {
                r.clear_caches();
                Backend::render(&mut r, &input)?;
            }
            if it > 0 {
                cpu.push(t0.elapsed().as_secs_f64() * 1e3 / batch as f64);
            }
        }
        let g = median(&mut wall);
        let c = median(&mut cpu);
        rows.push(Row {
            config: label.into(),
            colour: colour.into(),
            gpu_frame_ms: g,
            gpu_fps: 1e3 / g,
            gpu_stage_ms: stages.into_iter().map(|(k, mut v)| (k, median(&mut v))).collect(),
            cpu_frame_ms: c,
            cpu_over_gpu: c / g,
        });
    }
    let report =
        Report { adapter: gpu.describe(), software: gpu.is_software(), timestamps: gpu.timestamps, size, frames, rows };
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("relit bench --device gpu: {} at {size}², {frames} timed frames (paper: ≤ 5)", report.adapter);
    if report.software {
        println!("software adapter: a correctness run, not a speed measurement");
    }
    let stage_names = ["visibility", "shading", "projection", "colour", "fill", "march", "encode"];
    print!("{:<26}{:>10}{:>9}", "config", "GPU ms", "GPU fps");
    for s in stage_names {
        print!("{:>11}", s);
    }
    println!("{:>10}{:>9}", "CPU ms", "CPU/GPU");
    for r in &report.rows {
        print!("{:<26}{:>10.2}{:>9.1}", r.config, r.gpu_frame_ms, r.gpu_fps);
        for s in stage_names {
            match r.gpu_stage_ms.get(s) {
                Some(v) => print!("{:>11.3}", v),
                None => print!("{:>11}", "-"),
            }
        }
        println!("{:>10.2}{:>9.2}", r.cpu_frame_ms, r.cpu_over_gpu);
    }
    println!("colour: lite student (shipped weights); paper physics (no shipped paper student)");
    Ok(())
}
