//! `relit capture`: write, extend and describe light-stage captures.

use super::load_subject;
use crate::frame::scene::Hands;
use crate::subject::Subject;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Subcommand, Debug)]
pub enum CaptureCmd {
    /// Render a light-stage capture (groups of 5 lights, every third frame fully lit).
    /// Resumable: rerun the same command to finish an interrupted capture.
    Synth {
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        spec: CaptureArgs,
    },
    /// Ground truth under held-out envmaps for held-out poses (the same rig and sequence seed).
    Envgt {
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        spec: CaptureArgs,
        /// Held-out poses to render.
        #[arg(long, default_value_t = 4)]
        poses: usize,
        /// Held-out procedural envmaps (the test half of the fixed split).
        #[arg(long, default_value_t = 4)]
        envmaps: usize,
        /// Extra envmap files (.exr/.hdr/.png/.jpg) to include: repeat the flag or separate
        /// them with commas. Each is loaded before anything is written.
        #[arg(long, value_delimiter = ',')]
        envmap_file: Vec<String>,
    },
    /// Summarise a capture and check that it is complete and readable.
    Info { dir: PathBuf },
}

#[derive(Args, Debug, Clone)]
pub struct CaptureArgs {
    #[arg(long, default_value_t = 460)]
    pub lights: usize,
    #[arg(long, default_value_t = 12)]
    pub cameras: usize,
    /// Image width and height.
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    #[arg(long, default_value_t = 20)]
    pub segments: usize,
    #[arg(long, default_value_t = 6)]
    pub frames_per_segment: usize,
    /// right, left or both.
    #[arg(long, default_value = "right")]
    pub hands: String,
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    #[arg(long, default_value_t = 1)]
    pub bounces: u32,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Render only this worker's share: `i/n` renders frames f with f % n == i.
    #[arg(long)]
    pub shard: Option<String>,
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("`shard` must be i/n with 0 <= i < n, got {s:?}");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

impl CaptureArgs {
    pub fn spec(&self) -> Result<crate::capture::synth::OlatSpec> {
        use crate::capture::synth::OlatSpec;
        let d = OlatSpec::default();
        if self.size == 0 || self.size > 4096 {
            bail!("`size` must be in 1..=4096, got {}", self.size);
        }
        if self.cameras == 0 || self.segments == 0 || self.frames_per_segment == 0 || self.spp == 0 {
            bail!("`cameras`, `segments`, `frames-per-segment` and `spp` must be ≥ 1");
        }
        Ok(OlatSpec {
            rig: crate::capture::rig::RigSpec {
                lights: self.lights,
                cameras: self.cameras,
                width: self.size,
                height: self.size,
                seed: self.seed,
                ..d.rig
            },
            sides: Hands::parse(&self.hands).map_err(anyhow::Error::msg)?.sides(),
            segments: self.segments,
            frames_per_segment: self.frames_per_segment,
            render: crate::capture::format::RenderParams {
                spp: self.spp,
                bounces: self.bounces,
                seed: self.seed,
                ..d.render
            },
            seed: self.seed,
            ..d
        })
    }
}

fn run_synth(
    out: &Path,
    manifest: &crate::capture::format::Manifest,
    subject: &Subject,
    spec: &CaptureArgs,
) -> Result<()> {
    use crate::capture::synth::{synth, SynthOptions};
    let shard = spec.shard.as_deref().map(parse_shard).transpose()?;
    let rep = synth(out, manifest, subject, SynthOptions { progress: !spec.quiet, max_images: None, shard })?;
    say!(
        "{}: rendered {} images, skipped {} already done, {:.1} s ({:.2} Msamples/s)",
        out.display(),
        rep.rendered,
        rep.skipped,
        rep.seconds,
        if rep.seconds > 0.0 { rep.samples as f64 / rep.seconds / 1e6 } else { 0.0 }
    );
    Ok(())
}

fn capture_info(dir: &Path) -> Result<()> {
    use crate::capture::format::{Capture, Lit};
    use crate::capture::sequence::Split;
    let c = Capture::open(dir)?;
    let m = &c.manifest;
    let full = m.frames.iter().filter(|f| matches!(f.lit, Lit::Full { .. })).count();
    let test = m.frames.iter().filter(|f| f.split == Split::Test).count();
    say!(
        "{} ({:?}, format v{}), subject {} ({}…)",
        dir.display(),
        m.kind,
        m.version,
        m.subject.name,
        &m.subject.sha256[..12]
    );
    say!(
        "  {} lights in {} groups, {} cameras ({}×{}), {} envmaps",
        m.lights.len(),
        m.groups.len(),
        m.cameras.len(),
        m.cameras[0].width,
        m.cameras[0].height,
        m.envmaps.len()
    );
    say!(
        "  {} frames ({} train / {} test, {} fully lit), {} spp, {} bounce(s)",
        m.frames.len(),
        m.frames.len() - test,
        test,
        full,
        m.render.spp,
        m.render.bounces
    );
    let done = c.done();
    say!("  images: {done} of {} present", m.images());
    c.check_complete()?;
    // Read every image back: sizes and values are checked.
    for f in 0..m.frames.len() {
        for k in 0..m.cameras.len() {
            c.read_image(f, k)?;
        }
    }
    say!("  complete; every image reads back");
    Ok(())
}

pub fn run(cmd: CaptureCmd) -> Result<()> {
    match cmd {
        CaptureCmd::Synth { out, spec } => {
            let subject = load_subject(spec.subject.as_deref())?;
            let m = crate::capture::synth::olat_manifest(&subject, &spec.spec()?);
            run_synth(&out, &m, &subject, &spec)
        }
        CaptureCmd::Envgt { out, spec, poses, envmaps, envmap_file } => {
            let subject = load_subject(spec.subject.as_deref())?;
            let (_, mut test) = crate::envmap::sets::train_test(spec.seed, 0, envmaps);
            for (i, f) in envmap_file.iter().enumerate() {
                // A file that does not load is refused here, before the manifest is written,
                // so a failed capture leaves no capture.json behind.
                crate::envmap::Envmap::load(Path::new(f)).with_context(|| format!("`envmap-file` {f:?}"))?;
                test.push(crate::envmap::sets::EnvEntry { name: format!("file{i:02}"), spec: f.clone() });
            }
            let m = crate::capture::synth::envgt_manifest(&subject, &spec.spec()?, poses, test);
            run_synth(&out, &m, &subject, &spec)
        }
        CaptureCmd::Info { dir } => capture_info(&dir),
    }
}
