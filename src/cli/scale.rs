//! `relit bench scale`: how a cold frame's time grows with the work — resolution, hands,
//! envmap grid and tier — one axis at a time from the bench's scene (lite, 256², one hand,
//! 16×32 grid, default knobs, the shipped student where it applies), per stage, with the stage
//! that dominates each row. A benchmark, never a test.

use crate::envmap::{procedural, LightGrid};
use crate::features::shading::ShadingGrid;
use crate::frame::scene::{arrange, camera_preset};
use crate::frame::{Knobs, Prepared, Renderer, SceneHand, Timings};
use crate::math::Side;
use crate::subject::pose::Pose;
use crate::subject::{Subject, Tier};
use anyhow::Result;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct ScaleArgs {
    /// Directory for scale.md, scale.csv, scale.json, scale.svg and scale.png.
    #[arg(long, default_value = "results/scale")]
    pub out: PathBuf,
    /// Timed cold frames per row (after one warm-up frame); the row is their median.
    #[arg(long, default_value_t = 5)]
    pub frames: usize,
}

/// The stages a row splits its time into: the frame's, then the tone map.
const PARTS: [&str; 8] = ["lbs", "bvh", "visibility", "shading", "projection", "colour", "march", "tonemap"];

#[derive(Serialize, Clone)]
pub struct Row {
    /// The axis varied (resolution, hands, env_grid, tier).
    pub axis: String,
    pub setting: String,
    /// Colour model: the shipped student (lite, default subject) or physics elsewhere.
    pub colour: String,
    /// Median per part (ms), in `PARTS` order.
    pub parts_ms: Vec<f64>,
    /// Median of whole frames (ms), tone map included.
    pub total_ms: f64,
    pub rays: u64,
    /// The part with the largest median.
    pub dominant: String,
}

struct Case {
    axis: &'static str,
    setting: String,
    tier: Tier,
    size: u32,
    hands: usize,
    grid: (usize, usize),
}

fn scene(subject: &Subject, hands: usize) -> Result<Vec<SceneHand>> {
    let mut h = vec![(Side::Right, Pose::preset("relaxed", Side::Right)?)];
    if hands == 2 {
        h.push((Side::Left, Pose::preset("pinch", Side::Left)?));
    }
    Ok(arrange(subject, &h, 0.0))
}

pub fn run(a: &ScaleArgs) -> Result<()> {
    let subject = Arc::new(Subject::default_subject());
    let base = Case { axis: "", setting: String::new(), tier: Tier::Lite, size: 256, hands: 1, grid: (16, 32) };
    let mut cases = Vec::new();
    for size in [64u32, 128, 256, 512, 1024] {
        cases.push(Case { axis: "resolution", setting: format!("{size}²"), size, ..base });
    }
    for hands in [1usize, 2] {
        cases.push(Case { axis: "hands", setting: hands.to_string(), hands, ..base });
    }
    for grid in [(8usize, 16usize), (16, 32), (32, 64)] {
        cases.push(Case { axis: "env_grid", setting: format!("{}×{}", grid.0, grid.1), grid, ..base });
    }
    for tier in [Tier::Tiny, Tier::Lite, Tier::Paper] {
        cases.push(Case { axis: "tier", setting: tier.name().into(), tier, ..base });
    }
    let env = procedural::from_name("studio").map_err(anyhow::Error::msg)?;
    let knobs = Knobs::default();
    let mut prepared: Vec<(Tier, Arc<Prepared>)> = Vec::new();
    let mut rows = Vec::new();
    for c in &cases {
        let p = match prepared.iter().find(|(t, _)| *t == c.tier) {
            Some((_, p)) => p.clone(),
            None => {
                let p = Arc::new(Prepared::new(subject.clone(), c.tier));
                prepared.push((c.tier, p.clone()));
                p
            }
        };
        let hands = scene(&subject, c.hands)?;
        let cam = camera_preset("front", &subject, &hands, c.size, c.size)?;
        let grid = LightGrid::from_envmap(&env, c.grid.0, c.grid.1, 0.0, knobs.spec_sub);
        let sgrid = ShadingGrid::new(&grid);
        let mut r = Renderer::new(p.clone(), knobs);
        r.model = crate::nn::shipped::student(&p).map(|m| m as Arc<dyn crate::frame::ColourModel>);
        let colour = if r.model.is_some() { "student" } else { "physics" };
        let mut px = Vec::new();
        let (mut parts, mut totals) = (vec![Vec::new(); PARTS.len()], Vec::new());
        let mut rays = 0;
        for f in 0..a.frames.max(1) + 1 {
            r.clear_caches();
            let t0 = Instant::now();
            let t: Timings = r.render(&hands, &grid, &sgrid, &cam)?;
            let tt = Instant::now();
            crate::encode::tonemap_rgba8(&r.image, crate::encode::ToneMap::default(), &mut px);
            let tone = tt.elapsed().as_secs_f64();
            let total = t0.elapsed().as_secs_f64();
            if f == 0 {
                continue;
            }
            for (i, s) in PARTS.iter().enumerate() {
                parts[i].push(if *s == "tonemap" { tone } else { t.get(s) } * 1e3);
            }
            totals.push(total * 1e3);
            rays = rays.max(r.rays);
        }
        let parts_ms: Vec<f64> = parts.iter_mut().map(|v| crate::cli::bench::median(v)).collect();
        let dominant = PARTS[parts_ms.iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1)).map_or(0, |m| m.0)];
        let row = Row {
            axis: c.axis.into(),
            setting: c.setting.clone(),
            colour: colour.into(),
            total_ms: crate::cli::bench::median(&mut totals),
            parts_ms,
            rays,
            dominant: dominant.into(),
        };
        eprintln!("{} {}: {:.1} ms ({} dominates)", row.axis, row.setting, row.total_ms, row.dominant);
        rows.push(row);
    }
    std::fs::create_dir_all(&a.out)?;
    let md = markdown(&rows, a.frames);
    crate::encode::write_atomic(&a.out.join("scale.md"), md.as_bytes())?;
    let mut csv =
        format!("axis,setting,colour,{},total_ms,rays,dominant\n", PARTS.map(|p| format!("{p}_ms")).join(","));
    for r in &rows {
        let parts: Vec<String> = r.parts_ms.iter().map(|v| format!("{v:.3}")).collect();
        csv += &format!(
            "{},{},{},{},{:.3},{},{}\n",
            r.axis,
            r.setting,
            r.colour,
            parts.join(","),
            r.total_ms,
            r.rays,
            r.dominant
        );
    }
    crate::encode::write_atomic(&a.out.join("scale.csv"), csv.as_bytes())?;
    let json = serde_json::json!({
        "machine_threads": rayon::current_num_threads(),
        "frames": a.frames,
        "parts": PARTS,
        "rows": rows,
    });
    crate::encode::write_atomic(&a.out.join("scale.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    print!("{md}");
    match plot(&rows, &a.out) {
        Ok(()) => println!("wrote {}/scale.{{md,csv,json,svg,png}}", a.out.display()),
        // The tables are the result; a missing font only loses the picture.
        Err(e) => println!("wrote {}/scale.{{md,csv,json}}; no plot: {e}", a.out.display()),
    }
    Ok(())
}

fn markdown(rows: &[Row], frames: usize) -> String {
    let mut s = format!(
        "Medians of {frames} cold frames per row ({} threads); ms per stage, tone map included.\n\n",
        rayon::current_num_threads()
    );
    s += "| axis | setting | colour |";
    for p in PARTS {
        s += &format!(" {p} |");
    }
    s += " total ms | rays | dominant |\n|---|---|---|";
    s += &"---:|".repeat(PARTS.len() + 2);
    s += "---|\n";
    for r in rows {
        s += &format!("| {} | {} | {} |", r.axis, r.setting, r.colour);
        for v in &r.parts_ms {
            s += &format!(" {v:.1} |");
        }
        s += &format!(" {:.1} | {} | {} |\n", r.total_ms, r.rays, r.dominant);
    }
    s
}

/// Stacked bars, one per row, grouped by axis: each stage's median share of the frame.
fn plot(rows: &[Row], dir: &Path) -> Result<(), crate::cli::trade::PlotError> {
    use crate::cli::trade::PlotError;
    crate::cli::trade::register_font()?;
    let mut svg = String::new();
    draw(plotters::backend::SVGBackend::with_string(&mut svg, (1000, 520)), rows)?;
    let svg_path = dir.join("scale.svg");
    crate::encode::write_atomic(&svg_path, svg.as_bytes())
        .map_err(|source| PlotError::Io { path: svg_path.clone(), source })?;
    let (w, h) = (1400u32, 728u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw(plotters::backend::BitMapBackend::with_buffer(&mut buf, (w, h)), rows)?;
    let img = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| PlotError::Plot("plot buffer size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| PlotError::Plot(e.to_string()))?;
    let png_path = dir.join("scale.png");
    crate::encode::write_atomic(&png_path, &png).map_err(|source| PlotError::Io { path: png_path.clone(), source })
}

fn draw<DB: plotters::prelude::DrawingBackend>(backend: DB, rows: &[Row]) -> Result<(), crate::cli::trade::PlotError>
where
    DB::ErrorType: 'static,
{
    use crate::cli::trade::PlotError;
    use plotters::prelude::*;
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Plot(e.to_string());
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let hi = rows.iter().fold(0.0f64, |m, r| m.max(r.parts_ms.iter().sum()));
    let n = rows.len();
    let labels: Vec<String> = rows.iter().map(|r| format!("{} {}", r.axis, r.setting)).collect();
    let mut chart = ChartBuilder::on(&root)
        .caption("relit: a cold frame's time by stage as the work grows", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(90)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..n as f64 - 0.5, 0.0..hi * 1.08)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .x_label_style(("sans-serif", 12).into_font().transform(FontTransform::Rotate90))
        .y_desc("median ms per frame")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    for (k, part) in PARTS.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let bars: Vec<Rectangle<(f64, f64)>> = rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let below: f64 = r.parts_ms[..k].iter().sum();
                Rectangle::new([(i as f64 - 0.38, below), (i as f64 + 0.38, below + r.parts_ms[k])], colour.filled())
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(err)?
            .label(*part)
            .legend(move |(x, y)| Rectangle::new([(x - 6, y - 6), (x + 6, y + 6)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
