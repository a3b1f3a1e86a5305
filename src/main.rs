//! The `trisect` binary: parse the command line, run it, map errors to exit codes.

use clap::Parser;

fn main() {
    let cli = trisect::cli::Cli::parse();
    if let Err(e) = trisect::cli::run(cli) {
        eprintln!("trisect: {e}");
        std::process::exit(e.exit_code());
    }
}
