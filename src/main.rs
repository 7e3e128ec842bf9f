//! The `foadrc` command line: a thin layer over the library (see `foadrc --help`).

fn main() {
    // Ctrl-C during a long search: the best design it had found, then the usual status (the
    // handler belongs to the binary: the Python package, in-process, keeps Python's Ctrl-C).
    let _ = ctrlc::set_handler(|| {
        if let Some(text) = foadrc::cli::interrupted() {
            println!("{text}");
        }
        std::process::exit(130);
    });
    std::process::exit(foadrc::cli::run(std::env::args_os()));
}
