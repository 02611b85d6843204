//! Command-line interface (clap). Every flag has an env fallback `RELIT_…`; the defaults run
//! the embedded subject with no files at all.
//!
//! One room per command family: `render` (render, teacher render), `serve`, `client`,
//! `capture`, `train`, `eval`, `subject`, and the benchmarks (`bench` with `scale`, `trade`,
//! `iou`, `texture`, `gpu_bench`); this file holds the command tree, the dispatcher and the
//! loaders every command shares.

/// `println!` for reports: a closed stdout (`relit render … | head`) loses the report, never
/// the work (Rust's `println!` panics on a broken pipe). Files are written before reports.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

pub mod bench;
pub mod capture;
pub mod client;
pub mod eval;
pub mod gpu_bench;
pub mod iou;
pub mod render;
pub mod scale;
pub mod serve;
pub mod subject;
pub mod texture;
pub mod trade;
pub mod train;

pub use capture::{CaptureArgs, CaptureCmd};
pub use client::ClientArgs;
pub use eval::EvalArgs;
pub use render::{colour_model, run_render, RenderArgs, TeacherCmd};
pub use serve::ServeArgs;
pub use subject::SubjectCmd;
pub use train::{TrainArgs, TrainCmd, STUDENT_SAMPLES, STUDENT_STEPS, TEACHER_STEPS};

use crate::envmap::{procedural, Envmap};
use crate::frame::Timings;
use crate::math::Side;
use crate::subject::pose::{Pose, PoseFile};
use crate::subject::Subject;
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(name = "relit", version, about = "Neural relighting of articulated hands (RelightableHands)")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a relit hand to PNG (and optionally EXR / depth).
    Render(Box<RenderArgs>),
    /// Subject tools: import a skinned glTF hand, export the default one, describe a subject.
    #[command(subcommand)]
    Subject(SubjectCmd),
    /// Per-stage latency medians and knob errors (a benchmark, never a test).
    Bench(crate::cli::bench::BenchArgs),
    /// The synthetic light stage: write, inspect and extend captures.
    #[command(subcommand)]
    Capture(CaptureCmd),
    /// Serve relit hands over gRPC (health, reflection; Prometheus metrics on their own port).
    Serve(ServeArgs),
    /// Stream a moving hand to a server and save the frames it sends back.
    Client(ClientArgs),
    /// Train the networks: the OLAT teacher from a capture, the students from teacher renders.
    #[command(subcommand)]
    Train(TrainCmd),
    /// Table 2 and Figure 7: every method against the teacher and the ground truth.
    Eval(EvalArgs),
    /// The OLAT teacher: offline high-quality renders under an envmap (sum over its lights).
    #[command(subcommand)]
    Teacher(TeacherCmd),
    /// Write a procedural envmap as EXR.
    Envmap {
        /// Preset (sky, studio, random, uniform, black, with `:key=value,...`).
        #[arg(long, env = "RELIT_ENVMAP", default_value = "sky")]
        envmap: String,
        #[arg(long)]
        out: PathBuf,
    },
}

/// The default subject, or the one in `dir` (registered with the model registry, so that
/// student weights stored beside it, `DIR/models/TIER/student.safetensors`, serve it).
pub fn load_subject(dir: Option<&Path>) -> Result<Subject> {
    match dir {
        None => Ok(Subject::default_subject()),
        Some(d) => {
            let s = crate::subject::bundle::load(d).with_context(|| format!("loading subject {}", d.display()))?;
            crate::nn::registry::Registry::global().add_subject_dir(&s.content_hash(), d);
            Ok(s)
        }
    }
}

/// An envmap from a preset name or a file path.
pub fn load_envmap(spec: &str) -> Result<Envmap> {
    let p = Path::new(spec);
    let is_file = p.extension().is_some() && (p.exists() || spec.contains('/'));
    if is_file {
        let (env, rep) = Envmap::load(p)?;
        if !rep.is_clean() {
            eprintln!(
                "envmap {}: clamped {} negative and {} non-finite texel values to 0",
                p.display(),
                rep.clamped_negative,
                rep.non_finite
            );
        }
        Ok(env)
    } else {
        Ok(procedural::from_name(spec)?)
    }
}

pub fn load_pose(spec: &str, subject: &Subject, side: Side) -> Result<Pose> {
    let sk = &subject.hand(side).with_context(|| format!("subject has no {} hand", side.name()))?.skeleton;
    let mut pose = if spec.ends_with(".json") {
        let text = std::fs::read_to_string(spec).with_context(|| format!("reading pose {spec}"))?;
        PoseFile::parse(&text)?.to_pose(sk)?
    } else {
        Pose::preset(spec, side)?
    };
    for c in pose.clamp_to_limits(sk) {
        eprintln!("pose ({}): {c}", side.name());
    }
    Ok(pose)
}

pub fn print_timings(label: &str, t: &Timings) {
    let mut parts: Vec<String> = Timings::STAGES.iter().map(|s| format!("{s} {:.2}", t.get(s) * 1e3)).collect();
    if t.gpu > 0.0 {
        parts.push(format!("device {:.2}", t.gpu * 1e3));
    }
    say!("{label}: {} | total {:.2} ms", parts.join(", "), t.total() * 1e3);
}

fn parse_side(s: &str) -> Result<Side> {
    match s {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        _ => bail!("`side` must be right or left, got {s:?}"),
    }
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(a) => run_render(&a),
        Command::Train(cmd) => train::run(cmd),
        Command::Eval(a) => eval::run_eval(&a),
        Command::Teacher(TeacherCmd::Render { render, share, quiet }) => {
            render::run_teacher_render(&render, share, quiet)
        }
        Command::Bench(b) => crate::cli::bench::run(&b),
        Command::Capture(cmd) => capture::run(cmd),
        Command::Serve(a) => serve::run(&a),
        Command::Client(a) => {
            let rt = tokio::runtime::Runtime::new()?;
            rt.block_on(client::run(&a))
        }
        Command::Envmap { envmap, out } => {
            let env = load_envmap(&envmap)?;
            env.write_exr(&out)?;
            say!("wrote {} ({}×{}, energy {:.4})", out.display(), env.width, env.height, env.energy());
            Ok(())
        }
        Command::Subject(cmd) => subject::run(cmd),
    }
}
