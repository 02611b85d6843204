use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = relit::cli::Cli::parse();
    match relit::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
