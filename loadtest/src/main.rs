use clap::Parser;

/// Load test for a relit server: N sessions streaming a moving hand.
#[derive(Parser, Debug)]
struct Args {
    #[arg(long, env = "RELIT_SERVER", default_value = "http://127.0.0.1:50051")]
    server: String,
    #[arg(long, default_value_t = 4)]
    sessions: usize,
    #[arg(long, default_value_t = 72.0)]
    rate: f64,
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
    /// Write the JSON report here as well as to stdout.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let ok =
        (1..=1000).contains(&a.sessions) && a.seconds > 0.0 && a.seconds <= 3600.0 && a.rate > 0.0 && a.rate <= 1000.0;
    if !ok {
        anyhow::bail!("`sessions` must be in 1..=1000, `seconds` in (0, 3600], `rate` in (0, 1000]");
    }
    let cfg = relit_loadtest::Config {
        server: a.server,
        sessions: a.sessions,
        rate_hz: a.rate,
        seconds: a.seconds,
        size: a.size,
        tier: a.tier,
        visibility: a.visibility,
        token: a.token,
        static_pose: a.static_pose,
    };
    let rep = relit_loadtest::run(&cfg).await;
    let json = serde_json::to_string_pretty(&rep)?;
    println!("{json}");
    if let Some(p) = a.json {
        std::fs::write(p, &json)?;
    }
    Ok(())
}
