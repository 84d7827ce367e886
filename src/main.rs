//! The `batten` command. Until the format readers land it prints its version and usage.

use std::process::ExitCode;

const USAGE: &str = "\
usage: batten [--version | --help]

batten converts curves between SVG, Wavefront OBJ and glTF 2.0 and cleans them up.
This build has the geometry library only: the subcommands (convert, inspect, plot)
arrive with the format readers. See README.md.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("--version" | "-V") => {
            println!("batten {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        None | Some("--help" | "-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("batten: unknown argument '{other}'\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
