//! The `trisect` binary: parse the command line, run it, map errors to exit codes.

fn main() {
    trisect::scene::pages::map_large_allocations();
    let cli = trisect::cli::Cli::parse_or_exit();
    if let Err(e) = trisect::cli::run(cli) {
        eprintln!("trisect: {e}");
        std::process::exit(e.exit_code());
    }
}
