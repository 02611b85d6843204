//! `relit client`: opens a stream, sends a hand that waves from relaxed to fist at a set
//! rate, and saves what comes back.

use crate::server::client::{default_open, moving_frame};
use crate::server::proto::{self, relit_client::RelitClient};
use crate::subject::Subject;
use clap::Args;
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub async fn run(a: &super::ClientArgs) -> anyhow::Result<()> {
    let mut endpoint = tonic::transport::Channel::from_shared(a.server.clone())?;
    if let Some(ca) = &a.ca_cert {
        // TLS against a server certificate signed by (or equal to) this CA certificate.
        let pem = std::fs::read(ca).map_err(|e| anyhow::anyhow!("`ca-cert` {}: {e}", ca.display()))?;
        let mut tls =
            tonic::transport::ClientTlsConfig::new().ca_certificate(tonic::transport::Certificate::from_pem(pem));
        if let Some(d) = &a.tls_domain {
            tls = tls.domain_name(d.clone());
        }
        endpoint = endpoint.tls_config(tls)?;
    }
    let mut client = RelitClient::new(endpoint.connect().await?);
    let subject = Subject::default_subject();
    let (tx, rx) = tokio::sync::mpsc::channel(8);
    tx.send(proto::StreamRequest { msg: Some(proto::stream_request::Msg::Open(default_open(a.size))) }).await?;
    let frames = a.frames;
    let period = Duration::from_secs_f64(1.0 / a.rate.max(0.1));
    let subj = subject.clone();
    tokio::spawn(async move {
        let t0 = Instant::now();
        for k in 0..frames {
            let mut f = moving_frame(&subj, k);
            f.client_time_us = t0.elapsed().as_micros() as i64;
            if tx.send(proto::StreamRequest { msg: Some(proto::stream_request::Msg::Frame(f)) }).await.is_err() {
                break;
            }
            tokio::time::sleep_until(tokio::time::Instant::from_std(t0 + period * (k as u32 + 1))).await;
        }
    });
    let mut req = tonic::Request::new(tokio_stream::wrappers::ReceiverStream::new(rx));
    if let Some(t) = &a.token {
        req.metadata_mut().insert("authorization", format!("Bearer {t}").parse()?);
    }
    let mut replies = client.stream(req).await?.into_inner();
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d)?;
    }
    let (mut n, mut last_skipped) = (0u64, 0u64);
    let t0 = Instant::now();
    while let Some(r) = replies.message().await? {
        n += 1;
        last_skipped = r.skipped;
        if let (Some(d), Some(v)) = (&a.out, r.views.first()) {
            crate::encode::write_atomic(&d.join(format!("frame{:05}.png", r.seq)), &v.image)?;
        }
        if r.seq + 1 >= frames {
            break;
        }
    }
    println!(
        "received {n} frames in {:.2} s ({} skipped by the server as superseded)",
        t0.elapsed().as_secs_f64(),
        last_skipped
    );
    Ok(())
}

#[derive(Args, Debug, Clone)]
pub struct ClientArgs {
    #[arg(long, env = "RELIT_SERVER", default_value = "http://127.0.0.1:50051")]
    pub server: String,
    #[arg(long, default_value_t = 30)]
    pub frames: u64,
    /// Frames per second to send.
    #[arg(long, default_value_t = 72.0)]
    pub rate: f64,
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Directory for the received frames (PNG); none = do not save.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long, env = "RELIT_TOKEN")]
    pub token: Option<String>,
    /// Speak TLS, trusting this CA certificate (PEM); use an https:// server address.
    #[arg(long, env = "RELIT_CA_CERT")]
    pub ca_cert: Option<PathBuf>,
    /// Server name to verify the certificate against (default: the address's host).
    #[arg(long)]
    pub tls_domain: Option<String>,
}
