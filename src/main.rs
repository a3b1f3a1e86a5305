//! The `trisect` binary: parse the command line, run it, map errors to exit codes.

fn main() {
    trisect::scene::memory::map_large_allocations();
    let cli = trisect::cli::Cli::parse_or_exit();
    if let Err(e) = cli.run() {
        eprintln!("trisect: {e}");
        std::process::exit(e.exit_code());
    }
}
