//! The browser viewer in a real browser: Debian's headless Chromium, WebGL2 on SwiftShader,
//! driven over the DevTools protocol on `--remote-debugging-pipe` (fds 3 and 4, messages
//! ending in NUL), against an in-process server with `--web-listen`.

use relit::server::{serve_on_with_web, Config};
use relit::subject::{Subject, Tier};
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, RawFd};
use std::os::unix::process::CommandExt;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The Chromium binary on PATH; None (after saying why) where there is none, which fails
/// instead under `RELIT_REQUIRE_BROWSER=1` (set by `.ci/run`, which installs it).
fn chromium() -> Option<std::path::PathBuf> {
    for c in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(out) = std::process::Command::new("which").arg(c).output() {
            if out.status.success() {
                return Some(String::from_utf8_lossy(&out.stdout).trim().into());
            }
        }
    }
    let why = "no Chromium on PATH (chromium, chromium-browser or google-chrome; Debian: apt-get install -y chromium)";
    assert!(std::env::var("RELIT_REQUIRE_BROWSER").map_or(true, |v| v != "1"), "RELIT_REQUIRE_BROWSER=1 but {why}");
    eprintln!("skipping browser test: {why}");
    None
}

/// A DevTools session over the pipe.
struct Cdp {
    child: std::process::Child,
    to: std::fs::File,
    from: std::fs::File,
    buf: Vec<u8>,
    id: u64,
    session: Option<String>,
    _profile: std::path::PathBuf,
}

impl Cdp {
    fn launch(browser: &std::path::Path, url: &str) -> Cdp {
        let (mut a, mut b) = ([0 as RawFd; 2], [0 as RawFd; 2]);
        // SAFETY: two fresh pipes; the child gets their ends as fds 3 (its input) and 4.
        unsafe {
            assert_eq!(libc::pipe(a.as_mut_ptr()), 0);
            assert_eq!(libc::pipe(b.as_mut_ptr()), 0);
        }
        let (child_in, child_out) = (a[0], b[1]);
        let profile = std::env::temp_dir().join(format!("relit-chromium-{}", std::process::id()));
        let mut cmd = std::process::Command::new(browser);
        cmd.args([
            "--headless=new",
            "--remote-debugging-pipe",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--no-sandbox",
            "--no-first-run",
            "--disable-gpu-sandbox",
            "--window-size=800,600",
            &format!("--user-data-dir={}", profile.display()),
            url,
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
        // SAFETY: only async-signal-safe calls (dup2) between fork and exec.
        unsafe {
            cmd.pre_exec(move || {
                if libc::dup2(child_in, 3) < 0 || libc::dup2(child_out, 4) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = cmd.spawn().expect("start chromium");
        // SAFETY: our ends of the pipes, owned from here on.
        let (to, from) = unsafe {
            libc::close(child_in);
            libc::close(child_out);
            (std::fs::File::from_raw_fd(a[1]), std::fs::File::from_raw_fd(b[0]))
        };
        Cdp { child, to, from, buf: Vec::new(), id: 0, session: None, _profile: profile }
    }

    /// Send a command and wait for its result (events in between are dropped).
    fn call(&mut self, method: &str, params: serde_json::Value) -> serde_json::Value {
        self.id += 1;
        let mut msg = serde_json::json!({"id": self.id, "method": method, "params": params});
        if let Some(s) = &self.session {
            msg["sessionId"] = s.clone().into();
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.to.write_all(&bytes).unwrap();
        loop {
            while let Some(end) = self.buf.iter().position(|&b| b == 0) {
                let m: serde_json::Value = serde_json::from_slice(&self.buf[..end]).unwrap();
                self.buf.drain(..=end);
                if m["id"].as_u64() == Some(self.id) {
                    assert!(m.get("error").is_none(), "{method}: {}", m["error"]);
                    return m["result"].clone();
                }
            }
            let mut chunk = [0u8; 1 << 16];
            let n = self.from.read(&mut chunk).unwrap();
            assert!(n > 0, "chromium closed the DevTools pipe");
            self.buf.extend_from_slice(&chunk[..n]);
        }
    }

    /// Attach to the page the browser opened.
    fn attach(&mut self) {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let t = self.call("Target.getTargets", serde_json::json!({}));
            if let Some(p) = t["targetInfos"].as_array().unwrap().iter().find(|t| t["type"] == "page") {
                let id = p["targetId"].clone();
                let r = self.call("Target.attachToTarget", serde_json::json!({"targetId": id, "flatten": true}));
                self.session = Some(r["sessionId"].as_str().unwrap().to_string());
                return;
            }
            assert!(Instant::now() < deadline, "chromium opened no page");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn eval(&mut self, js: &str) -> serde_json::Value {
        let r = self.call("Runtime.evaluate", serde_json::json!({"expression": js, "returnByValue": true}));
        r["result"]["value"].clone()
    }
}

impl Drop for Cdp {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self._profile);
    }
}

fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("base64: {c}"),
    };
    let s: Vec<u8> = s.bytes().filter(|&c| c != b'=').collect();
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    for ch in s.chunks(4) {
        let v: Vec<u32> = ch.iter().map(|&c| val(c) as u32).collect();
        let n = v.iter().enumerate().fold(0u32, |a, (i, x)| a | (x << (18 - 6 * i)));
        out.extend_from_slice(&n.to_be_bytes()[1..ch.len()]);
    }
    out
}

/// Start the server with its viewer; the viewer's base URL.
fn start(rt: &tokio::runtime::Runtime) -> (String, tokio::sync::oneshot::Sender<()>) {
    rt.block_on(async {
        let grpc = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let web = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let url = format!("http://{}", web.local_addr().unwrap());
        let (stop, rx) = tokio::sync::oneshot::channel::<()>();
        let config = Config { warm_tiers: vec![Tier::Lite], ..Config::default() };
        tokio::spawn(async move {
            serve_on_with_web(grpc, Some(web), vec![Arc::new(Subject::default_subject())], config, async {
                let _ = rx.await;
            })
            .await
            .unwrap();
        });
        (url, stop)
    })
}

/// Texture mode in headless Chromium: updates arrive, the page draws at least twice per
/// update received, nothing fails, and the screenshot shows a lit hand on the background.
#[test]
fn the_viewer_draws_relit_hands_in_a_real_browser() {
    let Some(browser) = chromium() else { return };
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    let (url, _stop) = start(&rt);
    // The page is served before the subject is ready; the viewer reconnects until then.
    // Poses at 8 Hz by default: page, SwiftShader and server share this machine's cores, and
    // the page must be seen drawing faster than it receives. RELIT_BROWSER_HZ measures others.
    let hz: u32 = std::env::var("RELIT_BROWSER_HZ").ok().and_then(|v| v.parse().ok()).unwrap_or(8);
    let mut cdp = Cdp::launch(&browser, &format!("{url}/?mode=texture&hands=right&hz={hz}"));
    cdp.attach();
    let deadline = Instant::now() + Duration::from_secs(120);
    let stats = loop {
        std::thread::sleep(Duration::from_secs(2));
        let s = cdp.eval("JSON.stringify(window.relitStats || null)");
        let s: serde_json::Value = serde_json::from_str(s.as_str().unwrap_or("null")).unwrap();
        if s["received"].as_u64().unwrap_or(0) >= 10 {
            break s;
        }
        assert!(Instant::now() < deadline, "fewer than 10 texture updates in 120 s: {s}");
    };
    // Let it run a few more seconds at steady state, then read the counters.
    std::thread::sleep(Duration::from_secs(4));
    let s: serde_json::Value =
        serde_json::from_str(cdp.eval("JSON.stringify(window.relitStats)").as_str().unwrap()).unwrap();
    let (received, displayed) = (s["received"].as_u64().unwrap(), s["displayed"].as_u64().unwrap());
    eprintln!("viewer stats: {s} (first at 10 updates: {stats})");
    let shot = cdp.call("Page.captureScreenshot", serde_json::json!({"format": "png"}));
    let png = base64_decode(shot["data"].as_str().unwrap());
    if let Ok(path) = std::env::var("RELIT_BROWSER_SHOT") {
        std::fs::write(path, &png).unwrap();
    }
    assert_eq!(s["errors"].as_u64(), Some(0), "the page saw errors: {}", s["lastError"]);
    assert_eq!(s["mode"], "texture");
    assert_eq!(s["model"], "student", "the shipped student lights the default subject at lite");
    assert!(received >= 10, "{received} updates");
    assert!(displayed >= 2 * received, "the page drew {displayed} frames for {received} updates");
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    // The canvas sits at (16, 16), 512 px wide; its background is (20, 20, 26) in sRGB and
    // the stats overlay is grey text. A hand is a blob of lit skin: count canvas pixels well
    // off the background, redder than blue.
    let mut lit = 0;
    for y in 0..img.height() {
        for x in 0..img.width().min(540) {
            let p = img.get_pixel(x, y);
            if p[0] as i32 + p[1] as i32 + p[2] as i32 > 3 * 60 && p[0] > p[2] {
                lit += 1;
            }
        }
    }
    assert!(lit > 5_000, "no hand in the screenshot: {lit} lit canvas pixels");

    // Frames mode: the server's rendered view, drawn as a sprite.
    cdp.call("Page.navigate", serde_json::json!({"url": format!("{url}/?mode=frames&hands=both&hz=8")}));
    let deadline = Instant::now() + Duration::from_secs(60);
    let s = loop {
        std::thread::sleep(Duration::from_secs(1));
        let v = cdp.eval("JSON.stringify(window.relitStats || null)");
        let s: serde_json::Value = serde_json::from_str(v.as_str().unwrap_or("null")).unwrap();
        if s["mode"] == "frames" && s["received"].as_u64().unwrap_or(0) >= 5 {
            break s;
        }
        assert!(Instant::now() < deadline, "fewer than 5 frames in 60 s: {s}");
    };
    assert_eq!(s["errors"].as_u64(), Some(0), "the page saw errors: {}", s["lastError"]);
    let shot = cdp.call("Page.captureScreenshot", serde_json::json!({"format": "png"}));
    let img = image::load_from_memory(&base64_decode(shot["data"].as_str().unwrap())).unwrap().to_rgb8();
    let lit = (0..img.height())
        .flat_map(|y| (0..img.width().min(540)).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y);
            p[0] as i32 + p[1] as i32 + p[2] as i32 > 3 * 60 && p[0] > p[2]
        })
        .count();
    assert!(lit > 5_000, "no hands in the frames-mode screenshot: {lit} lit canvas pixels");
}
