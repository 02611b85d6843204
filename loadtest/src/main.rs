use clap::Parser;

/// Load test for a relit server: N sessions streaming a moving hand.
#[derive(Parser, Debug)]
struct Args {
    #[arg(long, env = "RELIT_SERVER", default_value = "http://127.0.0.1:50051")]
    server: String,
    #[arg(long, default_value_t = 4)]
    sessions: usize,
    /// Poses per second each session sends.
    #[arg(long, default_value_t = 72.0)]
    rate: f64,
    /// The frame rate each session asks for at open (`OpenSession.fps`, what admission costs
    /// it by); default: --rate.
    #[arg(long)]
    fps: Option<f64>,
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    #[arg(long, default_value_t = 256)]
    size: u32,
    #[arg(long, default_value = "lite")]
    tier: String,
    /// Visibility knob for every session (full, off, grid/F, adaptive/F).
    #[arg(long, default_value = "")]
    visibility: String,
    #[arg(long, env = "RELIT_TOKEN")]
    token: Option<String>,
    /// Send the same pose every frame (the per-session caches then hit).
    #[arg(long)]
    static_pose: bool,
    /// `frames` (rendered views) or `texture` (relit UV maps, DELIVERY_TEXTURE).
    #[arg(long, default_value = "frames")]
    delivery: String,
    /// Knob preset for every session: fast, balanced, quality (empty: the defaults).
    #[arg(long, default_value = "")]
    preset: String,
    /// Two views per session, the second eye 64 mm to the right of the first.
    #[arg(long)]
    stereo: bool,
    /// With --stereo: the view-dependent features once at the centre eye (`Knobs.stereo_shared`).
    #[arg(long)]
    stereo_shared: bool,
    /// Write the JSON report here as well as to stdout.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// Start a server of its own (`relit serve` as a child process on a free local port;
    /// ignores --server), once per --max-batch value. The binary: `RELIT_BIN`, else the
    /// `relit` beside this one, else `relit` on PATH.
    #[arg(long, alias = "in-process")]
    spawn: bool,
    /// Own server: most frames per decoder batch, one run per value (e.g. 1,8 compares
    /// batching off and on).
    #[arg(long, value_delimiter = ',', default_value = "8")]
    max_batch: Vec<usize>,
    /// Own server: worker threads.
    #[arg(long, default_value_t = 1)]
    workers: usize,
    /// Own server: longest a frame waits for its batch, milliseconds.
    #[arg(long, default_value_t = 2.0)]
    max_queue_delay_ms: f64,
    /// Admission check on its own server: one session alone, then `--sessions` at once
    /// (offer several times what the pool holds); reports the admitted sessions' p99
    /// against the lone one's.
    #[arg(long)]
    admission: bool,
    /// Soak on its own server: the load for `--seconds`, sampling the server process's RSS,
    /// descriptors and threads every 5 s; JSON (with --json) and a plot (PATH.svg beside it).
    #[arg(long)]
    soak: bool,
    /// On its own server: texture delivery against frames for each of `--delivery-sessions`
    /// concurrent sessions (each run `--seconds`, the other flags as given), written as a
    /// Markdown table to this path, a plot beside it (PATH.svg: updates/s against sessions)
    /// and the reports as JSON with --json.
    #[arg(long)]
    delivery_table: Option<std::path::PathBuf>,
    /// With --delivery-table: the session counts, one pair of runs (texture, frames) each.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8")]
    delivery_sessions: Vec<usize>,
    /// On its own server: the README's service table (8 sessions batching off and on at
    /// `grid/4`, one moving session, one static one, one at full visibility and 5 Hz; each
    /// `--seconds`), written as Markdown to this path (and the reports as JSON with --json).
    #[arg(long)]
    service_table: Option<std::path::PathBuf>,
    /// Soak under abuse on its own server: the honest load (the flags above) alone for 30 s,
    /// then for `--seconds` beside clients that try to buy big costs with small requests
    /// (`relit_loadtest::abuse`); JSON (with --json) and its Markdown (PATH.md). Exits
    /// non-zero when a bound did not hold.
    #[arg(long)]
    abuse: bool,
    /// With --abuse: the resident memory the server must stay under, MiB.
    #[arg(long, default_value_t = 1024.0)]
    rss_bound_mib: f64,
    /// With --abuse: the honest sessions' p99 may be at most this many times the lone run's.
    #[arg(long, default_value_t = 1.5)]
    p99_bound: f64,
    /// With --abuse: which abusers run, comma-separated, of bomb, unknown, silent, slow,
    /// preset, job, or none (default: all of them).
    #[arg(long, value_delimiter = ',')]
    abusers: Option<Vec<String>>,
    /// Write the Markdown summary (PATH.md) of a soak JSON written earlier, and exit.
    #[arg(long)]
    soak_markdown: Option<std::path::PathBuf>,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let ok =
        (1..=1000).contains(&a.sessions) && a.seconds > 0.0 && a.seconds <= 3600.0 && a.rate > 0.0 && a.rate <= 1000.0;
    if !ok {
        anyhow::bail!("`sessions` must be in 1..=1000, `seconds` in (0, 3600], `rate` in (0, 1000]");
    }
    if let Some(f) = a.fps.filter(|f| !(*f > 0.0 && *f <= 1000.0)) {
        anyhow::bail!("`fps` must be in (0, 1000], got {f}");
    }
    let cfg = relit_loadtest::Config {
        server: a.server,
        sessions: a.sessions,
        rate_hz: a.rate,
        fps_hz: a.fps,
        seconds: a.seconds,
        size: a.size,
        tier: a.tier,
        visibility: a.visibility,
        token: a.token,
        static_pose: a.static_pose,
        texture: match a.delivery.as_str() {
            "frames" => false,
            "texture" => true,
            d => anyhow::bail!("`delivery` must be frames or texture, got {d:?}"),
        },
        preset: a.preset,
        stereo: a.stereo,
        stereo_shared: a.stereo_shared,
    };
    let own = relit_loadtest::ServerOptions::new(a.workers, a.max_batch[0], a.max_queue_delay_ms)?;
    if let Some(p) = &a.soak_markdown {
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(p)?)?;
        write_atomic(&p.with_extension("md"), relit_loadtest::soak_markdown(&v).as_bytes())?;
        return Ok(());
    }
    let json = if let Some(table) = &a.service_table {
        let mut md = format!(
            "`relit-loadtest --service-table` against its own `relit serve` (clients and server share the machine's cores), {} tier, {}², one moving right hand per session unless static, {} s per row, the default model. The 8-session rows lift admission (`--max-load 16`) so that all eight stream and their frames can share batches; at the default `--max-load` the pool admits what it can hold (see Admission):\n\n| run | sessions streaming | frames/s (all sessions) | p50 / p99 latency | mean batch | skipped by the server |\n|---|---|---|---|---|---|\n",
            cfg.tier, cfg.size, cfg.seconds
        );
        let grid = relit_loadtest::Config { visibility: "grid/4".into(), ..cfg.clone() };
        let rows = [
            (
                format!("8 sessions at {} Hz, `grid/4`, batching off (`--max-batch 1`)", cfg.rate_hz),
                1,
                relit_loadtest::Config { sessions: 8, ..grid.clone() },
            ),
            (
                format!("8 sessions at {} Hz, `grid/4`, batching on (`--max-batch 8`)", cfg.rate_hz),
                8,
                relit_loadtest::Config { sessions: 8, ..grid.clone() },
            ),
            (
                format!("1 session at {} Hz, `grid/4`, moving", cfg.rate_hz),
                8,
                relit_loadtest::Config { sessions: 1, ..grid.clone() },
            ),
            (
                format!("1 session at {} Hz, `grid/4`, static pose (every cache hits)", cfg.rate_hz),
                8,
                relit_loadtest::Config { sessions: 1, static_pose: true, ..grid.clone() },
            ),
            (
                "1 session at 5 Hz, full visibility (no queueing)".to_string(),
                8,
                relit_loadtest::Config { sessions: 1, rate_hz: 5.0, visibility: "full".into(), ..cfg.clone() },
            ),
        ];
        let mut runs = Vec::new();
        for (label, mb, c) in rows {
            let mut o = relit_loadtest::ServerOptions::new(a.workers, mb, a.max_queue_delay_ms)?;
            if c.sessions > 1 {
                o.max_load = Some(16.0);
            }
            let rep = relit_loadtest::run_spawned(&c, &o).await?;
            eprintln!(
                "{label}: {:.2} frames/s, p50 {:.1} / p99 {:.1} ms",
                rep.throughput_fps, rep.latency_ms_p50, rep.latency_ms_p99
            );
            md.push_str(&format!(
                "| {label} | {} | {:.2} | {:.0} / {:.0} ms | {:.2} | {} |\n",
                rep.sessions_with_frames,
                rep.throughput_fps,
                rep.latency_ms_p50,
                rep.latency_ms_p99,
                rep.mean_batch,
                rep.skipped_by_server
            ));
            runs.push(serde_json::json!({ "run": label, "max_batch": mb, "report": rep }));
        }
        write_atomic(table, md.as_bytes())?;
        serde_json::to_string_pretty(&runs)?
    } else if let Some(table) = &a.delivery_table {
        if a.delivery_sessions.is_empty() || a.delivery_sessions.contains(&0) {
            anyhow::bail!("`delivery-sessions` must be session counts of 1 or more, got {:?}", a.delivery_sessions);
        }
        let mut md = format!(
            "Texture delivery against frames: `relit-loadtest --delivery-table` on its own server (`relit serve` beside the clients on the same cores), {} tier, `{}` knobs, poses sent at {} Hz ({} Hz asked at open) for {} s, views {}²{}, the default subject's moving right hand. Sessions the server refuses at open (admission by measured capacity) retry every 200 ms; *admitted* counts those that streamed, and the rates are per admitted session and over all of them.\n\n| sessions | delivery | admitted | updates/s per admitted session | updates/s, all sessions | pose → reply p50 / p99 | KiB/s per session | mean batch |\n|---|---|---|---|---|---|---|---|\n",
            cfg.tier,
            if cfg.preset.is_empty() { "default" } else { &cfg.preset },
            cfg.rate_hz,
            cfg.fps_hz.unwrap_or(cfg.rate_hz),
            cfg.seconds,
            cfg.size,
            match (cfg.stereo, cfg.stereo_shared) {
                (false, _) => "",
                (true, false) => " in stereo (two eyes 64 mm apart, each shaded at its own eye; a texture is lit for their centre)",
                (true, true) => " in stereo (two eyes 64 mm apart, `stereo_shared`: shaded once at their centre)",
            }
        );
        let mut runs = Vec::new();
        // Per delivery: (sessions, per admitted session), (sessions, all sessions).
        let mut curves: [[Vec<(f64, f64)>; 2]; 2] = Default::default();
        for &n in &a.delivery_sessions {
            for (k, texture) in [true, false].into_iter().enumerate() {
                let c = relit_loadtest::Config { sessions: n, texture, ..cfg.clone() };
                let rep = relit_loadtest::run_spawned(&c, &own).await?;
                eprintln!(
                    "{n} sessions, {}: {} admitted, {:.1} updates/s each, {:.1} in all, p50 {:.1} / p99 {:.1} ms, {:.0} KiB/s each",
                    rep.delivery,
                    rep.admitted,
                    rep.updates_per_s_per_session,
                    rep.throughput_fps,
                    rep.latency_ms_p50,
                    rep.latency_ms_p99,
                    rep.bytes_per_s_per_session / 1024.0
                );
                md.push_str(&format!(
                    "| {n} | {} | {} | {:.1} | {:.1} | {:.1} / {:.1} ms | {:.0} | {:.2} |\n",
                    rep.delivery,
                    rep.admitted,
                    rep.updates_per_s_per_session,
                    rep.throughput_fps,
                    rep.latency_ms_p50,
                    rep.latency_ms_p99,
                    rep.bytes_per_s_per_session / 1024.0,
                    rep.mean_batch
                ));
                curves[k][0].push((n as f64, rep.updates_per_s_per_session));
                curves[k][1].push((n as f64, rep.throughput_fps));
                runs.push(rep);
            }
        }
        let svg = relit_loadtest::svg_panels_over(
            "Delivery against concurrent sessions (relit serve, its clients on the same cores)",
            "sessions",
            &[
                ("texture, updates/s per admitted session", &curves[0][0]),
                ("texture, updates/s over all sessions", &curves[0][1]),
                ("frames, frames/s per admitted session", &curves[1][0]),
                ("frames, frames/s over all sessions", &curves[1][1]),
            ],
        );
        write_atomic(&table.with_extension("svg"), svg.as_bytes())?;
        write_atomic(table, md.as_bytes())?;
        serde_json::to_string_pretty(&runs)?
    } else if a.abuse {
        let mut ac = relit_loadtest::abuse::AbuseConfig {
            seconds: a.seconds,
            rss_bound_mib: a.rss_bound_mib,
            p99_bound: a.p99_bound,
            ..Default::default()
        };
        if let Some(only) = &a.abusers {
            ac = ac.only(only)?;
        }
        let rep = relit_loadtest::abuse::abuse_spawned(&cfg, &own, &ac).await?;
        let md = relit_loadtest::abuse::markdown(&rep, &cfg);
        eprintln!("{md}");
        if let Some(p) = &a.json {
            write_atomic(&p.with_extension("md"), md.as_bytes())?;
        }
        let json = serde_json::to_string_pretty(&rep)?;
        if let Some(p) = &a.json {
            write_atomic(p, json.as_bytes())?;
        }
        if !rep.held {
            anyhow::bail!("under abuse: {}", rep.broken.join("; "));
        }
        json
    } else if a.soak {
        let every = std::time::Duration::from_secs(5);
        let (rep, samples) = relit_loadtest::soak_spawned(&cfg, &own, every).await?;
        // Flat: the last minute's mean against the first minute's after a minute's warm-up.
        let window = |lo: f64, hi: f64, f: fn(&relit_loadtest::ProcSample) -> f64| {
            let v: Vec<f64> = samples.iter().filter(|s| s.t_s >= lo && s.t_s < hi).map(f).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        let end = samples.last().map_or(0.0, |s| s.t_s);
        let drift = |f: fn(&relit_loadtest::ProcSample) -> f64| {
            window(end - 60.0, end + 1.0, f) / window(60.0, 120.0, f).max(1e-9)
        };
        let (rss, fds, thr) =
            (drift(|s| s.rss_bytes as f64), drift(|s| s.open_fds as f64), drift(|s| s.threads as f64));
        eprintln!(
            "soak {:.0} s: {} admitted, {:.2} frames/s, p99 {:.1} ms; last minute / second minute: RSS {rss:.3}×, fds {fds:.3}×, threads {thr:.3}×",
            rep.seconds, rep.admitted, rep.throughput_fps, rep.latency_ms_p99
        );
        if let Some(p) = &a.json {
            let pts = |f: fn(&relit_loadtest::ProcSample) -> f64| -> Vec<(f64, f64)> {
                samples.iter().map(|s| (s.t_s, f(s))).collect()
            };
            let (r, d, t) =
                (pts(|s| s.rss_bytes as f64 / 1048576.0), pts(|s| s.open_fds as f64), pts(|s| s.threads as f64));
            let svg = relit_loadtest::svg_panels(
                &format!("relit serve under {} sessions at {} Hz: resources every 5 s", cfg.sessions, cfg.rate_hz),
                &[("RSS, MiB", &r), ("open descriptors", &d), ("threads", &t)],
            );
            write_atomic(&p.with_extension("svg"), svg.as_bytes())?;
        }
        let v = serde_json::json!({
            "workers": a.workers,
            "report": rep,
            "drift_last_over_second_minute": { "rss": rss, "open_fds": fds, "threads": thr },
            "samples": samples,
        });
        if let Some(p) = &a.json {
            write_atomic(&p.with_extension("md"), relit_loadtest::soak_markdown(&v).as_bytes())?;
        }
        serde_json::to_string_pretty(&v)?
    } else if a.admission {
        let alone = relit_loadtest::Config { sessions: 1, ..cfg.clone() };
        let unloaded = relit_loadtest::run_spawned(&alone, &own).await?;
        let loaded = relit_loadtest::run_spawned(&cfg, &own).await?;
        let ratio = loaded.latency_ms_p99 / unloaded.latency_ms_p99.max(1e-9);
        let offered = cfg.sessions as f64 / loaded.admitted.max(1) as f64;
        eprintln!(
            "alone: p99 {:.1} ms; {} offered, {} admitted ({offered:.1}× offered), {} opens refused; admitted p99 {:.1} ms ({ratio:.2}× alone)",
            unloaded.latency_ms_p99, cfg.sessions, loaded.admitted, loaded.refused_opens, loaded.latency_ms_p99
        );
        if let Some(p) = &a.json {
            let md = format!(
                "Admission: `relit-loadtest --admission` against its own `relit serve`, {} tier, {}², sessions at {} Hz for {} s. A lone session has p99 {:.1} ms; with {} offered at once ({offered:.1}× what the pool admits), {} admitted ({} opens refused and retried every 200 ms), and the admitted sessions' p99 is {:.1} ms, {ratio:.2}× the lone one's.\n",
                cfg.tier, cfg.size, cfg.rate_hz, cfg.seconds, unloaded.latency_ms_p99, cfg.sessions, loaded.admitted, loaded.refused_opens, loaded.latency_ms_p99
            );
            write_atomic(&p.with_extension("md"), md.as_bytes())?;
        }
        serde_json::to_string_pretty(&serde_json::json!({
            "workers": a.workers,
            "unloaded": unloaded,
            "loaded": loaded,
            "offered_over_admitted": offered,
            "p99_over_unloaded": ratio,
        }))?
    } else if a.spawn {
        let mut runs = Vec::new();
        for &mb in &a.max_batch {
            let o = relit_loadtest::ServerOptions::new(a.workers, mb, a.max_queue_delay_ms)?;
            let rep = relit_loadtest::run_spawned(&cfg, &o).await?;
            eprintln!(
                "max_batch {mb}: {:.2} frames/s, mean batch {:.2}, p50 {:.1} ms, p99 {:.1} ms",
                rep.throughput_fps, rep.mean_batch, rep.latency_ms_p50, rep.latency_ms_p99
            );
            runs.push(serde_json::json!({ "max_batch": mb, "workers": a.workers, "report": rep }));
        }
        if runs.len() > 1 {
            let fps = |i: usize| runs[i]["report"]["throughput_fps"].as_f64().unwrap_or(0.0);
            let ratio = fps(runs.len() - 1) / fps(0).max(1e-9);
            eprintln!("throughput ratio, last against first: {ratio:.2}×");
        }
        serde_json::to_string_pretty(&runs)?
    } else {
        serde_json::to_string_pretty(&relit_loadtest::run(&cfg).await)?
    };
    println!("{json}");
    if let Some(p) = a.json {
        write_atomic(&p, json.as_bytes())?;
    }
    Ok(())
}

/// Write through a temporary file beside `path` and a rename, so a killed run never leaves a
/// half-written result.
fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
