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
    /// One browser at a time: page, SwiftShader and server share this machine's cores.
    _turn: std::sync::MutexGuard<'static, ()>,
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
        static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
        let (mut a, mut b) = ([0 as RawFd; 2], [0 as RawFd; 2]);
        // SAFETY: two fresh pipes; the child gets their ends as fds 3 (its input) and 4.
        unsafe {
            assert_eq!(libc::pipe(a.as_mut_ptr()), 0);
            assert_eq!(libc::pipe(b.as_mut_ptr()), 0);
        }
        let (child_in, child_out) = (a[0], b[1]);
        static LAUNCHES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = LAUNCHES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let profile = std::env::temp_dir().join(format!("relit-chromium-{}-{n}", std::process::id()));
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
        Cdp { _turn: turn, child, to, from, buf: Vec::new(), id: 0, session: None, _profile: profile }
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
        // Admission far above the pool: these tests check the viewer, not capacity (the
        // service's tests do). The suite runs other tests beside them, and on a busy machine
        // the XR test's two texture sessions can each measure near one worker.
        let config = Config { warm_tiers: vec![Tier::Lite], max_load: 16.0, ..Config::default() };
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

/// The viewer's protobuf code is generated from `proto/` (protobuf-es, `npm run generate` in
/// src/server/web): the file descriptor it embeds, which its encoders and decoders read,
/// is the one protox compiles from the proto today, field for field. Stripped as protobuf-es
/// strips it on both sides: dependencies, source info and default JSON names.
#[test]
fn the_viewers_generated_protobuf_code_matches_the_proto() {
    use prost::Message;
    let web = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/server/web");
    let code = std::fs::read_to_string(web.join("gen/relit/v1/relit_pb.js")).unwrap();
    let start = code.find("fileDesc(\"").expect("relit_pb.js embeds its descriptor with fileDesc(\"…\")") + 10;
    let len = code[start..].find('"').unwrap();
    let embedded = prost_types::FileDescriptorProto::decode(&base64_decode(&code[start..start + len])[..]).unwrap();
    let set = prost_types::FileDescriptorSet::decode(relit::server::proto::DESCRIPTOR).unwrap();
    let mut proto = set.file.into_iter().find(|f| f.name() == "relit/v1/relit.proto").expect("relit.proto in the set");
    fn strip(f: &mut prost_types::FileDescriptorProto) {
        fn names(m: &mut prost_types::DescriptorProto) {
            for field in &mut m.field {
                field.json_name = None;
            }
            m.nested_type.iter_mut().for_each(names);
        }
        f.dependency.clear();
        f.source_code_info = None;
        f.message_type.iter_mut().for_each(names);
    }
    let mut embedded = embedded;
    strip(&mut embedded);
    strip(&mut proto);
    if embedded != proto {
        // Name what differs before failing on the whole.
        let by_name = |f: &prost_types::FileDescriptorProto| {
            f.message_type.iter().map(|m| (m.name().to_string(), format!("{m:?}"))).collect::<Vec<_>>()
        };
        let (a, b) = (by_name(&embedded), by_name(&proto));
        let differ: Vec<&str> = b
            .iter()
            .filter(|(n, d)| a.iter().find(|(m, _)| m == n).is_none_or(|(_, e)| e != d))
            .map(|(n, _)| n.as_str())
            .collect();
        panic!(
            "src/server/web/gen/relit/v1/relit_pb.js is not generated from proto/relit/v1/relit.proto as it is \
             (messages that differ or are missing: {differ:?}; services or enums otherwise): run \
             `npm ci && npm run generate` in src/server/web"
        );
    }
}

/// The viewer's WebXR path on an emulated headset (`?xr=emulate`: IWER's Quest 3 with tracked
/// hands): the page enters an immersive session with hand tracking through three.js, draws
/// both eyes side by side (two viewports, the device's IPD apart), sends the tracked joints
/// (they follow the emulated hand when it moves) and receives textures for them.
#[test]
fn the_viewer_runs_webxr_hand_tracking_on_an_emulated_headset() {
    let Some(browser) = chromium() else { return };
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    let (url, _stop) = start(&rt);
    let mut cdp = Cdp::launch(&browser, &format!("{url}/?mode=texture&hands=right&hz=8&xr=emulate"));
    cdp.attach();
    let json = |cdp: &mut Cdp, js: &str| -> serde_json::Value {
        serde_json::from_str(cdp.eval(&format!("JSON.stringify({js})")).as_str().unwrap_or("null")).unwrap()
    };
    // The button is enabled once the (emulated) runtime says immersive-vr is supported.
    let deadline = Instant::now() + Duration::from_secs(120);
    while json(&mut cdp, "!document.getElementById('xr').disabled") != true {
        assert!(Instant::now() < deadline, "the XR button was never enabled: {}", json(&mut cdp, "window.relitStats"));
        std::thread::sleep(Duration::from_millis(500));
    }
    // A real click (user activation), as a user enters XR.
    let r = json(
        &mut cdp,
        "(b => (b.scrollIntoView(), b.getBoundingClientRect().toJSON()))(document.getElementById('xr'))",
    );
    let (x, y) = (
        r["x"].as_f64().unwrap() + r["width"].as_f64().unwrap() / 2.0,
        r["y"].as_f64().unwrap() + r["height"].as_f64().unwrap() / 2.0,
    );
    for kind in ["mousePressed", "mouseReleased"] {
        let e = serde_json::json!({"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1});
        cdp.call("Input.dispatchMouseEvent", e);
    }
    let deadline = Instant::now() + Duration::from_secs(90);
    let s = loop {
        std::thread::sleep(Duration::from_secs(1));
        let s = json(&mut cdp, "window.relitStats");
        if s["xr"] == true && s["xrReceived"].as_u64().unwrap_or(0) >= 5 && s["xrFrames"].as_u64().unwrap_or(0) >= 30 {
            break s;
        }
        assert!(Instant::now() < deadline, "no XR session drawing and receiving textures in 90 s: {s}");
    };
    eprintln!("XR stats: {s}");
    assert_eq!(s["errors"].as_u64(), Some(0), "the page saw errors: {}", s["lastError"]);
    assert_eq!(s["mode"], "texture");
    assert!(s["xrPushes"].as_u64().unwrap() >= 5, "{s}");
    // Per-eye views: two, side by side, tiling the framebuffer, the device's IPD apart.
    assert_eq!(s["xrViews"], 2, "{s}");
    let vp: Vec<Vec<f64>> = serde_json::from_value(s["xrViewports"].clone()).unwrap();
    assert_eq!(vp.len(), 2);
    assert!(vp[0][2] > 0.0 && vp[0][2] == vp[1][2] && vp[1][0] == vp[0][0] + vp[0][2], "viewports {vp:?}");
    let ipd = json(&mut cdp, "window.relitXRDevice.ipd").as_f64().unwrap();
    let sep = s["xrEyeSeparation"].as_f64().unwrap();
    assert!((sep - ipd).abs() < 1e-3, "eyes {sep} m apart, the device's IPD is {ipd} m");
    // Both emulated hands are tracked and sent (the session reopened for both).
    let wrist = |s: &serde_json::Value, side: &str| -> Vec<f64> {
        serde_json::from_value(s["xrHands"][side].clone()).unwrap_or_else(|_| panic!("no {side} hand sent: {s}"))
    };
    let (right, left) = (wrist(&s, "right"), wrist(&s, "left"));
    assert!(right[0] > left[0] + 0.1, "right wrist {right:?}, left {left:?}");
    // The joints are the emulated hand's: move it 5 cm to the right and the wrist sent follows.
    cdp.eval("window.relitXRDevice.hands.right.position.x += 0.05");
    std::thread::sleep(Duration::from_secs(2));
    let moved = wrist(&json(&mut cdp, "window.relitStats"), "right");
    assert!(
        (moved[0] - right[0] - 0.05).abs() < 2e-3,
        "wrist at {right:?}, then {moved:?} after the hand moved +5 cm in x"
    );
    assert!((moved[1] - right[1]).abs() < 2e-3 && (moved[2] - right[2]).abs() < 2e-3, "{right:?} → {moved:?}");
    // Each eye's half of the canvas shows lit hands.
    let canvas = json(&mut cdp, "document.getElementById('view').getBoundingClientRect().toJSON()");
    let shot = cdp.call("Page.captureScreenshot", serde_json::json!({"format": "png"}));
    let png = base64_decode(shot["data"].as_str().unwrap());
    if let Ok(path) = std::env::var("RELIT_BROWSER_XR_SHOT") {
        std::fs::write(path, &png).unwrap();
    }
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    let (cx, cy) = (canvas["x"].as_f64().unwrap() as u32, canvas["y"].as_f64().unwrap() as u32);
    let (cw, ch) = (canvas["width"].as_f64().unwrap() as u32, canvas["height"].as_f64().unwrap() as u32);
    let lit_in = |x0: u32, x1: u32| {
        (cy..(cy + ch).min(img.height()))
            .flat_map(|y| (x0..x1.min(img.width())).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y);
                p[0] as i32 + p[1] as i32 + p[2] as i32 > 3 * 60 && p[0] > p[2]
            })
            .count()
    };
    let (l, r) = (lit_in(cx, cx + cw / 2), lit_in(cx + cw / 2, cx + cw));
    assert!(l > 1_000 && r > 1_000, "lit hand pixels: {l} in the left eye's half, {r} in the right's");
}
