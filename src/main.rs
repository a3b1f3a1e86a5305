//! The `trisect` binary: parse the command line, run it, map errors to exit codes.

/// Large allocations on huge pages (see the type).
#[global_allocator]
static ALLOCATOR: trisect::scene::memory::Allocator = trisect::scene::memory::Allocator;

fn main() {
    // The Draco decoding child (see `scene::load::draco`): not a command for people.
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some(trisect::scene::draco::CHILD_COMMAND) {
        std::process::exit(trisect::scene::draco::child_main(&args[2..]));
    }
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
