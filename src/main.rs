//! The `foadrc` command line: a thin layer over the library (see `foadrc --help`).

fn main() {
    std::process::exit(foadrc::cli::run(std::env::args_os()));
}
