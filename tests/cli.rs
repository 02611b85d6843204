//! The `relit` binary from outside: what a user's shell sees.

use std::process::{Command, Stdio};

fn relit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_relit"))
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("relit-cli-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `relit render … | head -0`: stdout is closed before the command reports, and the files
/// are written all the same (before any report), with a zero exit status.
#[test]
fn a_closed_stdout_loses_the_report_not_the_files() {
    let d = scratch("pipe");
    let (png, exr) = (d.join("a.png"), d.join("a.exr"));
    let mut child = relit()
        .args(["render", "--model", "physics", "--width", "32", "--height", "32", "--out"])
        .arg(&png)
        .arg("--exr")
        .arg(&exr)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away first
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    assert!(image::open(&png).is_ok(), "the PNG is whole");
    let exr_img = exr::prelude::read_first_rgba_layer_from_file(
        &exr,
        |r, _| vec![0.0f32; r.width() * r.height()],
        |px: &mut Vec<f32>, p, (r, _g, _b, a): (f32, f32, f32, f32)| px[p.y() * 32 + p.x()] = r + a,
    )
    .expect("the EXR is whole");
    assert!(exr_img.layer_data.channel_data.pixels.iter().any(|&v| v > 0.0), "the hand is in the EXR");
    std::fs::remove_dir_all(&d).ok();
}

/// `relit capture envgt --envmap-file …` loads every file before it writes anything: a bad
/// one is refused by name and leaves no manifest; a comma list names several files.
#[test]
fn envgt_refuses_a_bad_envmap_file_before_writing_anything() {
    let d = scratch("envgt");
    let good = d.join("sky.png");
    image::RgbImage::from_pixel(16, 8, image::Rgb([200, 210, 255])).save(&good).unwrap();
    let out = d.join("gt");
    let list = format!("{},{}", good.display(), d.join("missing.exr").display());
    let o = relit()
        .args(["capture", "envgt", "--quiet", "--poses", "1", "--envmaps", "0", "--size", "16", "--out"])
        .arg(&out)
        .args(["--envmap-file", &list])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("envmap-file") && err.contains("missing.exr"), "{err}");
    assert!(!out.join("capture.json").exists(), "no manifest of a capture that could not run");
    std::fs::remove_dir_all(&d).ok();
}

/// `relit serve` on a non-loopback address without a token is refused, naming the flag and
/// the way out; an empty RELIT_TOKEN counts as none.
#[test]
fn serving_the_network_without_a_token_is_refused() {
    for (args, field) in [
        (vec!["serve", "--listen", "0.0.0.0:0", "--metrics-listen", "off"], "`listen` 0.0.0.0:0"),
        (
            vec!["serve", "--listen", "127.0.0.1:0", "--web-listen", "0.0.0.0:0", "--metrics-listen", "off"],
            "`web-listen` 0.0.0.0:0",
        ),
    ] {
        let out =
            relit().args(&args).env("RELIT_TOKEN", "").env_remove("RELIT_ALLOW_UNAUTHENTICATED").output().unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(field) && err.contains("--allow-unauthenticated"), "{err}");
    }
}
