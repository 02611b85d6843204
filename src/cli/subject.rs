//! `relit subject`: import a skinned glTF hand, export the default one, write and describe
//! subject bundles.

use super::{load_subject, parse_side};
use crate::subject::{Subject, Tier};
use anyhow::{Context, Result};
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum SubjectCmd {
    /// Import a skinned glTF 2.0 hand (.glb/.gltf) into a subject bundle directory.
    Import {
        file: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Which hand the file holds (default: from joint names, else right).
        #[arg(long)]
        side: Option<String>,
    },
    /// Export a hand of the default subject as a skinned .glb.
    Export {
        #[arg(long, default_value = "right")]
        side: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the default subject as a bundle directory.
    Write {
        #[arg(long)]
        out: PathBuf,
    },
    /// Describe a subject (the default, or a bundle).
    Info {
        #[arg(long, env = "RELIT_SUBJECT")]
        subject: Option<PathBuf>,
    },
}

pub fn run(cmd: SubjectCmd) -> Result<()> {
    match cmd {
        SubjectCmd::Import { file, out, side } => {
            let side = side.as_deref().map(parse_side).transpose()?;
            let mut subject = crate::subject::gltf::import(&file, side)?;
            // The bundle's directory names the subject (what clients ask for).
            if let Some(n) = out.file_name().and_then(|n| n.to_str()) {
                subject.name = n.to_string();
            }
            crate::subject::bundle::write(&subject, &out)?;
            let h = &subject.hands[0];
            say!(
                "imported {} hand: {} vertices, {} triangles → {}",
                h.side().name(),
                h.coarse.vertex_count(),
                h.coarse.triangles.len(),
                out.display()
            );
            Ok(())
        }
        SubjectCmd::Export { side, out } => {
            let s = Subject::default_subject();
            let side = parse_side(&side)?;
            let hand = s.hand(side).context("no such hand")?;
            let bytes = crate::subject::gltf::export_glb(hand);
            crate::encode::write_atomic(&out, &bytes)?;
            say!("wrote {} ({} bytes)", out.display(), bytes.len());
            Ok(())
        }
        SubjectCmd::Write { out } => {
            crate::subject::bundle::write(&Subject::default_subject(), &out)?;
            say!("wrote {}", out.display());
            Ok(())
        }
        SubjectCmd::Info { subject } => {
            let s = load_subject(subject.as_deref())?;
            say!("subject {} (sha256 {})", s.name, s.content_hash());
            for h in &s.hands {
                say!(
                    "  {} hand: length {:.1} cm, coarse {} vertices / {} triangles, fine {} / {}",
                    h.side().name(),
                    h.skeleton.length() * 100.0,
                    h.coarse.vertex_count(),
                    h.coarse.triangles.len(),
                    h.fine.vertex_count(),
                    h.fine.triangles.len()
                );
            }
            for tier in Tier::ALL {
                let spec = tier.spec();
                let table = crate::subject::atlas::TexelTable::build(&s.hands[0].coarse, spec.uv_res, 4);
                let layout = crate::subject::primitives::Layout::build(&s.hands[0].coarse, &table, spec.prims);
                say!(
                "  tier {}: {}×{} primitives of {:?} voxels, UV {}², envmap {}×{}: {:.1}% of texels on charts, {} active primitives ({:.1}%)",
                tier.name(),
                spec.prims,
                spec.prims,
                spec.voxels,
                spec.uv_res,
                spec.env[0],
                spec.env[1],
                table.coverage() * 100.0,
                layout.slots.len(),
                layout.active_share() * 100.0
            );
            }
            Ok(())
        }
    }
}
