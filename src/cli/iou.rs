//! `relit bench iou`: the silhouette IoU of the march against the true hand (see `silhouette`)
//! for each tier, hand set, pose and camera, as a table, each tier's five worst views,
//! `iou.json` and an overlay PNG of each group's worst view.

use crate::frame::{Knobs, Prepared, Renderer, VisMode};
use crate::math::Side;
use crate::nn::eval::silhouette::{iou, masks, overlay, poses, Case, Masks, Summary};
use crate::subject::pose::Pose;
use crate::subject::{Subject, Tier};
use std::sync::Arc;

/// Measure every pose × camera for one, the other and both hands at each tier.
pub fn measure(tiers: &[Tier], random: usize, size: u32) -> anyhow::Result<(Vec<Case>, Vec<Summary>)> {
    let subject = Arc::new(Subject::default_subject());
    let poses = poses(random);
    let mut cases = Vec::new();
    let mut sums = Vec::new();
    for &tier in tiers {
        let prepared = Arc::new(Prepared::new(subject.clone(), tier));
        let mut r = Renderer::new(prepared, Knobs { visibility: VisMode::Off, ..Knobs::default() });
        for (label, sides) in
            [("right", &[Side::Right][..]), ("left", &[Side::Left]), ("both", &[Side::Right, Side::Left])]
        {
            let first = cases.len();
            for (pname, pose) in &poses {
                let hands: Vec<(Side, Pose)> = sides.iter().map(|&s| (s, pose(&subject, s))).collect();
                let scene = crate::frame::scene::arrange(&subject, &hands, 0.0);
                for camera in ["front", "three-quarter", "side"] {
                    let cam = crate::frame::scene::camera_preset(camera, &subject, &scene, size, size)?;
                    let Masks { march, truth, depth_offset: mut dz } = masks(&mut r, &subject, &scene, &cam)?;
                    let depth_mm = if dz.is_empty() {
                        0.0
                    } else {
                        let mid = dz.len() / 2;
                        *dz.select_nth_unstable_by(mid, f32::total_cmp).1 as f64 * 1e3
                    };
                    let true_px = truth.iter().filter(|t| **t).count().max(1) as f64;
                    let extra = march.iter().zip(&truth).filter(|(m, t)| **m && !**t).count() as f64 / true_px;
                    let missed = march.iter().zip(&truth).filter(|(m, t)| !**m && **t).count() as f64 / true_px;
                    cases.push(Case {
                        tier: tier.name().into(),
                        hands: label.into(),
                        pose: pname.clone(),
                        camera: camera.into(),
                        iou: iou(&march, &truth),
                        extra,
                        missed,
                        depth_mm,
                    });
                }
            }
            let group = &cases[first..];
            let n = group.len() as f64;
            let worst = group.iter().min_by(|a, b| a.iou.total_cmp(&b.iou)).expect("cases");
            sums.push(Summary {
                tier: tier.name().into(),
                hands: label.into(),
                views: group.len(),
                iou_mean: group.iter().map(|c| c.iou).sum::<f64>() / n,
                iou_min: worst.iou,
                worst: format!("{} {}", worst.pose, worst.camera),
                extra_mean: group.iter().map(|c| c.extra).sum::<f64>() / n,
                missed_mean: group.iter().map(|c| c.missed).sum::<f64>() / n,
                depth_mm: group.iter().map(|c| c.depth_mm).sum::<f64>() / n,
            });
        }
    }
    Ok((cases, sums))
}

#[derive(clap::Args, Debug)]
pub struct IouArgs {
    /// Tiers to measure (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "lite,paper")]
    pub tiers: Vec<String>,
    /// Seeded random poses besides the six presets.
    #[arg(long, default_value_t = 4)]
    pub random: usize,
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Where to write iou.json (every view) and, per (tier, hands), an overlay PNG of its
    /// worst view: grey where both cover, red where only the march does, blue where only the
    /// true hand does.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

pub fn run(a: &IouArgs) -> anyhow::Result<()> {
    let tiers = a.tiers.iter().map(|t| Tier::parse(t).map_err(anyhow::Error::msg)).collect::<Result<Vec<_>, _>>()?;
    let (cases, sums) = measure(&tiers, a.random, a.size)?;
    println!(
        "silhouette IoU of the march (alpha > ½) against the fine mesh (coverage > ½), {}², {} views per row",
        a.size,
        sums.first().map_or(0, |s| s.views)
    );
    println!(
        "{:<6} {:<6} {:>9} {:>9} {:>9} {:>9} {:>9}  worst view",
        "tier", "hands", "IoU mean", "IoU min", "extra", "missed", "depth mm"
    );
    for s in &sums {
        println!(
            "{:<6} {:<6} {:>9.3} {:>9.3} {:>8.1}% {:>8.1}% {:>+9.2}  {}",
            s.tier,
            s.hands,
            s.iou_mean,
            s.iou_min,
            s.extra_mean * 100.0,
            s.missed_mean * 100.0,
            s.depth_mm,
            s.worst
        );
    }
    // The five worst views of each tier, over its hand sets (what a fix has to lift).
    let mut worst_views = serde_json::Map::new();
    for &tier in &tiers {
        let mut of: Vec<&Case> = cases.iter().filter(|c| c.tier == tier.name()).collect();
        of.sort_by(|x, y| x.iou.total_cmp(&y.iou));
        of.truncate(5);
        println!("the five worst views at {}:", tier.name());
        println!("  {:<6} {:<10} {:<14} {:>6} {:>7} {:>7}", "hands", "pose", "camera", "IoU", "extra", "missed");
        for c in &of {
            println!(
                "  {:<6} {:<10} {:<14} {:>6.3} {:>6.1}% {:>6.1}%",
                c.hands,
                c.pose,
                c.camera,
                c.iou,
                c.extra * 100.0,
                c.missed * 100.0
            );
        }
        worst_views.insert(tier.name().into(), serde_json::to_value(&of)?);
    }
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)?;
        let subject = Subject::default_subject();
        for s in &sums {
            let worst = cases
                .iter()
                .filter(|c| c.tier == s.tier && c.hands == s.hands)
                .min_by(|x, y| x.iou.total_cmp(&y.iou))
                .expect("a group has views");
            let tier = Tier::parse(&worst.tier).map_err(anyhow::Error::msg)?;
            let sides: &[Side] = match worst.hands.as_str() {
                "right" => &[Side::Right],
                "left" => &[Side::Left],
                _ => &[Side::Right, Side::Left],
            };
            let pose = &poses(a.random).into_iter().find(|(n, _)| *n == worst.pose).expect("the pose").1;
            let hands: Vec<(Side, Pose)> = sides.iter().map(|&sd| (sd, pose(&subject, sd))).collect();
            let scene = crate::frame::scene::arrange(&subject, &hands, 0.0);
            let cam = crate::frame::scene::camera_preset(&worst.camera, &subject, &scene, a.size, a.size)?;
            let prepared = Arc::new(Prepared::new(Arc::new(subject.clone()), tier));
            let mut r = Renderer::new(prepared, Knobs { visibility: VisMode::Off, ..Knobs::default() });
            let Masks { march, truth, .. } = masks(&mut r, &subject, &scene, &cam)?;
            let png = crate::encode::encode_png_rgba8(a.size as usize, a.size as usize, &overlay(&march, &truth))
                .map_err(anyhow::Error::msg)?;
            let path = dir.join(format!("iou-{}-{}.png", s.tier, s.hands));
            crate::encode::write_atomic(&path, &png)?;
            println!("wrote {} ({} {}, IoU {:.3})", path.display(), worst.pose, worst.camera, worst.iou);
        }
        let json = serde_json::to_string_pretty(
            &serde_json::json!({ "summary": sums, "worst_views": worst_views, "views": cases }),
        )?;
        crate::encode::write_atomic(&dir.join("iou.json"), json.as_bytes())?;
        println!("wrote {}", dir.join("iou.json").display());
    }
    Ok(())
}
