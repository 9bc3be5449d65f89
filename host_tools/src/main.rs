//! `host-tools`: hopdem's ground tools. See `host-tools --help`.

use clap::Parser;
use host_tools::cmd::{Cli, error_line, run};

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_line(&e));
            std::process::ExitCode::FAILURE
        }
    }
}
