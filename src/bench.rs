//! `relit bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[arg(long)]
    pub json: bool,
}
pub fn run(_a: &BenchArgs) -> anyhow::Result<()> {
    anyhow::bail!("bench is being written")
}
