//! Seeded train/test envmap sets for the student and the evaluation: skies with a sun at
//! random elevations, studios, random lobes and coloured lights, as preset specs (strings
//! `procedural::from_name` understands), so a set is reproducible from its manifest. Real
//! EXR/HDR files can be appended as paths; they load through the same `from_spec`.

use super::{procedural, Envmap, EnvmapError};
use crate::math::Rng;

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvEntry {
    pub name: String,
    /// A preset spec or a file path.
    pub spec: String,
}

/// `n` specs from `seed`: kinds rotate sky, studio, random, coloured.
pub fn generate(seed: u64, n: usize, prefix: &str) -> Vec<EnvEntry> {
    let mut rng = Rng::new(seed ^ 0xE7);
    (0..n)
        .map(|i| {
            let spec = match i % 4 {
                0 => format!(
                    "sky:elev={:.1},azim={:.1},size={:.1},sun={:.2},sky={:.2}",
                    rng.range(5.0, 80.0),
                    rng.range(-180.0, 180.0),
                    rng.range(0.5, 4.0),
                    rng.range(2.0, 12.0),
                    rng.range(0.2, 1.0)
                ),
                // Turned by a random azimuth: six layouts alone would repeat across the
                // training, validation and test sets.
                1 => format!("studio:n={},azim={:.1}", 1 + rng.next_u64() % 6, rng.range(-180.0, 180.0)),
                _ => format!("random:seed={}", rng.next_u64() % 1_000_000),
            };
            EnvEntry { name: format!("{prefix}{i:03}"), spec }
        })
        .collect()
}

/// The fixed split: training and held-out sets from different seeds.
pub fn train_test(seed: u64, n_train: usize, n_test: usize) -> (Vec<EnvEntry>, Vec<EnvEntry>) {
    (generate(seed, n_train, "train"), generate(seed.wrapping_add(1_000_003), n_test, "test"))
}

/// Validation envmaps, disjoint from both halves of the fixed split (a third seed): what a
/// training run's held-out loss is measured under, so that choosing a run by it never looks
/// at the test envmaps that Table 2 reports.
pub fn validation(seed: u64, n: usize) -> Vec<EnvEntry> {
    generate(seed.wrapping_add(2_000_003), n, "val")
}

/// Resolve a spec: a file path (by extension) or a preset name.
pub fn from_spec(spec: &str) -> Result<(Envmap, super::LoadReport), EnvmapError> {
    let p = std::path::Path::new(spec);
    let ext = p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("exr" | "hdr" | "png" | "jpg" | "jpeg") => Envmap::load(p),
        _ => Ok((procedural::from_name(spec)?, super::LoadReport::default())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_are_seeded_disjoint_and_loadable() {
        // The shipped runs' sizes: 24 training envmaps, 8 validation, up to 16 test.
        let (tr, te) = train_test(1, 24, 16);
        assert_eq!(train_test(1, 24, 16), (tr.clone(), te.clone()));
        assert!(tr.iter().all(|a| te.iter().all(|b| a.spec != b.spec)));
        let va = validation(1, 8);
        assert!(va.iter().all(|v| tr.iter().chain(&te).all(|o| o.spec != v.spec)));
        for e in tr.iter().chain(&te).chain(&va) {
            let (env, _) = from_spec(&e.spec).unwrap();
            assert!(env.energy() > 0.0, "{}", e.spec);
        }
    }
}
