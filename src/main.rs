//! The `fairway` command-line tool (see `fairway --help`).
#![forbid(unsafe_code)]

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
