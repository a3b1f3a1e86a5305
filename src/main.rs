//! The `trisect` binary: parse the command line, run it, map errors to exit codes.

fn main() {
    trisect::scene::memory::map_large_allocations();
    let cli = trisect::cli::Cli::parse_or_exit();
    match cli.run() {
        Ok(()) => {}
        // The reader of our output is gone (`| head -1`): it has what it wanted.
        Err(e) if e.is_broken_pipe() => std::process::exit(0),
        Err(e) => {
            eprintln!("trisect: {e}");
            std::process::exit(e.exit_code());
        }
    }
}
