//! The README's measured figures are generated, not typed: every block between
//! `<!-- include: PATH -->` and `<!-- end include -->` holds the file PATH (relative to the
//! repository) verbatim, a `.md` file as Markdown and anything else in a ```text fence. The
//! files are what the commands write (`relit bench > results/bench.txt`, `relit eval`,
//! `relit bench iou`), so a README figure cannot drift from the results of the build that
//! made them. `RELIT_UPDATE_README=1 cargo test --release --test suite readme::` rewrites the blocks.

use std::path::Path;

const OPEN: &str = "<!-- include: ";
const CLOSE: &str = "<!-- end include -->";

/// The block's body for `path`'s content.
fn body(path: &str, content: &str) -> String {
    let content = content.trim_end();
    if path.ends_with(".md") {
        format!("{content}\n")
    } else {
        format!("```text\n{content}\n```\n")
    }
}

/// The README with every include block refilled from its file; the included paths.
fn refill(readme: &str, root: &Path) -> (String, Vec<String>) {
    let mut out = String::new();
    let mut paths = Vec::new();
    let mut rest = readme;
    while let Some(i) = rest.find(OPEN) {
        let after = &rest[i + OPEN.len()..];
        let end = after.find(" -->").expect("an include marker ends with -->");
        let path = after[..end].trim().to_string();
        let head_len = i + OPEN.len() + end + " -->".len();
        out.push_str(&rest[..head_len]);
        out.push('\n');
        let tail = &rest[head_len..];
        let stop = tail.find(CLOSE).unwrap_or_else(|| panic!("include of {path} has no `{CLOSE}`"));
        let content = std::fs::read_to_string(root.join(&path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        out.push_str(&body(&path, &content));
        out.push_str(CLOSE);
        rest = &tail[stop + CLOSE.len()..];
        paths.push(path);
    }
    out.push_str(rest);
    (out, paths)
}

#[test]
fn readme_figures_are_the_results_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let (want, paths) = refill(&readme, root);
    assert!(paths.len() >= 3, "the README includes its measured figures ({paths:?})");
    if std::env::var("RELIT_UPDATE_README").is_ok_and(|v| v == "1") {
        std::fs::write(root.join("README.md"), &want).unwrap();
        eprintln!("refilled {} blocks of README.md", paths.len());
        return;
    }
    if want != readme {
        let line = want.lines().zip(readme.lines()).position(|(a, b)| a != b).unwrap_or(0) + 1;
        panic!(
            "README.md line {line} differs from the results files it includes ({paths:?}); \
             run RELIT_UPDATE_README=1 cargo test --release --test suite readme::"
        );
    }
}

#[test]
fn refill_replaces_only_the_blocks() {
    let dir = std::env::temp_dir().join(format!("relit-readme-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("r")).unwrap();
    std::fs::write(dir.join("r/a.txt"), "x 1\ny 2\n").unwrap();
    std::fs::write(dir.join("r/b.md"), "| t |\n|---|\n").unwrap();
    let readme = "intro\n<!-- include: r/a.txt -->\nstale\n<!-- end include -->\nmid\n<!-- include: r/b.md -->\n<!-- end include -->\nend\n";
    let (out, paths) = refill(readme, &dir);
    assert_eq!(paths, ["r/a.txt", "r/b.md"]);
    assert_eq!(
        out,
        "intro\n<!-- include: r/a.txt -->\n```text\nx 1\ny 2\n```\n<!-- end include -->\nmid\n<!-- include: r/b.md -->\n| t |\n|---|\n<!-- end include -->\nend\n"
    );
    // Refilling a refilled README changes nothing.
    assert_eq!(refill(&out, &dir).0, out);
    std::fs::remove_dir_all(&dir).unwrap();
}
