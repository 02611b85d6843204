//! relit: neural relighting of articulated hand models (after RelightableHands, CVPR 2023).
//!
//! Module dependencies run one way, down `docs/architecture.md`'s table of layers: `math`,
//! `camera`, `error`, `files` → `subject`, `envmap` → `features`, `mvp`, `encode` → `frame` →
//! `capture` → `nn` → `gpu` → `server` → `cli` (a test holds the code to the table). Errors:
//! one enum per layer, each variant with a stable kind; the service maps them to codes in one
//! table (`server::refusal`).

// Numeric kernels index several parallel arrays by the same loop variable; iterator chains
// would hide that, so this lint is off crate-wide.
#![allow(clippy::needless_range_loop)]

pub mod camera;
pub mod capture;
#[cfg(feature = "render")]
pub mod cli;
pub mod encode;
pub mod envmap;
pub mod error;
pub mod features;
pub mod files;
pub mod frame;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
#[cfg(feature = "render")]
pub mod gpu;
pub mod math;
pub mod mvp;
pub mod nn;
pub mod server;
pub mod subject;

#[cfg(test)]
mod layers {
    use std::collections::BTreeMap;
    use std::path::Path;

    /// The layers of `docs/architecture.md`'s table, top first: each row's modules.
    fn table() -> Vec<(String, Vec<String>)> {
        let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/architecture.md"))
            .expect("docs/architecture.md");
        let section = doc.split("## Modules, in dependency order").nth(1).expect("the layers' section");
        let section = section.split("\n## ").next().unwrap_or(section);
        section
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| layer"))
            .map(|l| {
                let cells: Vec<&str> = l.split('|').map(str::trim).collect();
                let modules =
                    cells[2].split('`').skip(1).step_by(2).map(|m| m.trim_end_matches('/').to_string()).collect();
                (cells[1].to_string(), modules)
            })
            .collect()
    }

    /// Every top-level module `crate::m` that the code of `file` names outside comments.
    fn uses(file: &Path, out: &mut Vec<(String, String)>) {
        let text = std::fs::read_to_string(file).expect("source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for part in code.split("crate::").skip(1) {
                let m: String = part.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                out.push((m, format!("{}:{}", file.display(), n + 1)));
            }
        }
    }

    fn sources(path: &Path, out: &mut Vec<std::path::PathBuf>) {
        if path.is_dir() {
            for e in std::fs::read_dir(path).expect("dir") {
                sources(&e.expect("entry").path(), out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path.to_path_buf());
        }
    }

    /// The code keeps to the documented layers: no module names one in a row below its own,
    /// and every module of `src/` is in the table. (A module may use the others in its row;
    /// `fuzzing`, a test harness over the whole library, is outside the table.)
    #[test]
    fn every_module_uses_only_its_layer_and_the_ones_above() {
        let rows = table();
        let mut layer: BTreeMap<String, usize> = BTreeMap::new();
        for (i, (_, modules)) in rows.iter().enumerate() {
            for m in modules {
                if !m.contains("::") && !m.contains('.') {
                    layer.insert(m.clone(), i);
                }
            }
        }
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut wrong = Vec::new();
        for e in std::fs::read_dir(&src).expect("src") {
            let path = e.expect("entry").path();
            let name = path.file_stem().and_then(|n| n.to_str()).unwrap_or("").to_string();
            if ["lib", "main", "fuzzing"].contains(&name.as_str()) || path.extension().is_some_and(|e| e != "rs") {
                continue;
            }
            let Some(&own) = layer.get(&name) else {
                wrong.push(format!("src/{name} is in no layer of docs/architecture.md"));
                continue;
            };
            let mut files = Vec::new();
            sources(&path, &mut files);
            let mut used = Vec::new();
            for f in &files {
                uses(f, &mut used);
            }
            for (m, at) in used {
                if let Some(&theirs) = layer.get(&m) {
                    if theirs > own {
                        wrong.push(format!("{at}: {name} ({}) uses {m} ({})", rows[own].0, rows[theirs].0));
                    }
                }
            }
        }
        assert!(layer.len() >= 15, "the table lists {} modules", layer.len());
        assert!(wrong.is_empty(), "{} arrows run up the table:\n{}", wrong.len(), wrong.join("\n"));
    }

    /// What the format fuzz targets build on, the library without `render`, resolves without
    /// the networks' and the GPU's crates; the default build has them (so the check can fail).
    #[test]
    fn the_formats_build_without_burn_and_wgpu() {
        let tree = |extra: &[&str]| {
            let out = std::process::Command::new(env!("CARGO"))
                .args(["tree", "--offline", "-p", "relit", "-e", "normal", "--prefix", "none"])
                .args(extra)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .expect("cargo tree runs");
            assert!(out.status.success(), "cargo tree: {}", String::from_utf8_lossy(&out.stderr));
            String::from_utf8(out.stdout).expect("utf-8")
        };
        let heavy = |t: &str| -> Vec<String> {
            let names = ["burn ", "burn-flex ", "wgpu ", "wgpu-core ", "naga ", "gemm "];
            t.lines().filter(|l| names.iter().any(|n| l.starts_with(n))).map(str::to_string).collect()
        };
        let light = tree(&["--no-default-features", "--features", "fuzzing"]);
        assert!(heavy(&light).is_empty(), "the formats pull {:?}", heavy(&light));
        assert!(light.lines().any(|l| l.starts_with("exr ")) && light.lines().any(|l| l.starts_with("gltf ")));
        let full = tree(&[]);
        assert!(heavy(&full).len() >= 4, "the default build: {:?}", heavy(&full));
    }
}
