//! The `foadrc` command line: a thin layer over the library (see `foadrc --help`).

mod cli;

fn main() {
    std::process::exit(cli::run(std::env::args_os()));
}
