//! `host-tools`: hopdem's ground tools. See `host-tools --help`.

use clap::Parser;
use host_tools::cmd::{Cli, run};

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
