//! `relit eval`: Table 2 and Figure 7, every method against the teacher and the ground truth.

use super::load_subject;
use crate::frame::Prepared;
use crate::subject::Tier;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Ground-truth captures (`relit capture envgt`) as NAME=DIR, e.g. right=gt-r,left=gt-l,both=gt-b.
    #[arg(long, value_delimiter = ',', required = true)]
    pub captures: Vec<String>,
    /// Directory with teacher.safetensors and the students' weights.
    #[arg(long, default_value = "models/default/lite")]
    pub models: PathBuf,
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    #[arg(long, default_value = "lite")]
    pub tier: String,
    /// Cameras per (pose, envmap).
    #[arg(long, default_value_t = 4)]
    pub cameras: usize,
    /// Teacher light budget (share of envmap energy kept).
    #[arg(long, default_value_t = 1.0)]
    pub share: f32,
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
    /// Also score the teacher's direct-light physics shadowed by the coarse meshes (a ray per
    /// texel and light; slower): with the "direct light" and "physics only" rows it splits the
    /// students' physics gap into shading and shadowing.
    #[arg(long)]
    pub decompose: bool,
    /// Also write one PNG per image into this folder: the ground truth, the teacher, ours and
    /// physics only on the metric's scale, above each one's signed error against the truth
    /// (red brighter, blue darker; the silhouette band, where the masks disagree or meet, grey).
    #[arg(long)]
    pub images: Option<PathBuf>,
    /// Sharp lights in the students' features: the light grid's N brightest cells lit and
    /// shadowed per texel (the `sharp` knob, 0..=16; 0: none) for every student and physics
    /// only. Unset: each student's own (what its weights were trained on), physics only
    /// with ours'.
    #[arg(long)]
    pub sharp: Option<usize>,
}

/// The table header's note on the students' sharp lights (none when nothing has them).
fn sharp_note(
    flag: Option<usize>,
    students: &[crate::nn::student::Student],
    opts: &crate::nn::eval::EvalOptions,
) -> String {
    match flag {
        Some(k) if k > 0 => format!("; the students' features with {k} sharp lights (`--sharp`)"),
        Some(_) => String::new(),
        None => {
            let with: Vec<String> = students
                .iter()
                .filter(|s| s.variant.visibility() && opts.sharp_of(s) > 0)
                .map(|s| format!("{} {}", s.variant.label(), opts.sharp_of(s)))
                .collect();
            if with.is_empty() {
                String::new()
            } else {
                format!(
                    "; sharp lights in the features as trained: {}, physics only {}",
                    with.join(", "),
                    opts.physics_sharp(students)
                )
            }
        }
    }
}

pub fn run_eval(a: &EvalArgs) -> Result<()> {
    use crate::nn::student::{Student, Variant};
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    if a.cameras == 0 || !(a.share > 0.0 && a.share <= 1.0) {
        bail!("`cameras` must be > 0 and `share` in (0, 1], got {} and {}", a.cameras, a.share);
    }
    let mut caps = Vec::new();
    for c in &a.captures {
        let Some((name, dir)) = c.split_once('=') else { bail!("`captures` entries are NAME=DIR, got {c:?}") };
        caps.push((name.to_string(), crate::capture::format::Capture::open(Path::new(dir))?));
    }
    let prepared = Arc::new(Prepared::new(subject, tier));
    let dev = burn::tensor::Device::default();
    let (tspec, tnet) = crate::nn::weights::load(&a.models.join("teacher.safetensors"), &dev)?;
    let teacher = crate::nn::teacher::Teacher::new(tspec, tnet, dev.clone());
    let mut students = Vec::new();
    for v in Variant::ALL {
        let p = a.models.join(format!("{}.safetensors", v.name()));
        if p.exists() {
            let (spec, net) = crate::nn::weights::load(&p, &dev)?;
            students.push(Student { variant: v, spec, net, dev: dev.clone() });
        } else {
            eprintln!("skipping {}: {} not found", v.label(), p.display());
        }
    }
    std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
    if let Some(d) = &a.images {
        std::fs::create_dir_all(d).with_context(|| d.display().to_string())?;
    }
    let opts = crate::nn::eval::EvalOptions {
        cameras: a.cameras,
        share: a.share,
        progress: !a.quiet,
        decompose: a.decompose,
        images: a.images.clone(),
        sharp: a.sharp,
    };
    let t0 = std::time::Instant::now();
    let table =
        crate::nn::eval::evaluate(&prepared, &caps, &teacher, &students, &opts, &a.out).map_err(anyhow::Error::msg)?;
    let md = format!(
        "# Table 2 (relit, {} tier)\n\n{} images: held-out poses × held-out envmaps × {} cameras; teacher with {:.0} lights per envmap on average (budget {}){}.\n{}",
        a.tier,
        table.images,
        a.cameras,
        table.teacher_lights.0 as f64 / table.teacher_lights.1.max(1) as f64,
        a.share,
        sharp_note(a.sharp, &students, &opts),
        table.markdown() + &table.per_envmap_markdown()
    );
    crate::encode::write_atomic(&a.out.join("table2.md"), md.as_bytes())?;
    crate::encode::write_atomic(&a.out.join("table2.csv"), table.csv().as_bytes())?;
    let bd =
        format!("# Where the error sits ({} tier, the images of table2.md)\n\n{}", a.tier, table.breakdown_markdown());
    crate::encode::write_atomic(&a.out.join("error_breakdown.md"), bd.as_bytes())?;
    crate::encode::write_atomic(&a.out.join("per_image.csv"), table.per_image_csv().as_bytes())?;
    say!("{md}\n{bd}");
    eprintln!(
        "eval: {:.1} s; wrote {}/table2.md, table2.csv, error_breakdown.md, per_image.csv, figure7_*.png",
        t0.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}
