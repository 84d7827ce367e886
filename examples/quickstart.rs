//! Quick start: read an OBJ file's curves (any `cstype`), and write them back as cubic
//! Bezier curves, with a line about each on standard error.
//!
//! ```text
//! cargo run --example quickstart -- formats/obj/wave.obj
//! ```

use batten::io::obj::{self, WriteOptions};
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: quickstart FILE.obj");
        return ExitCode::from(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(1);
        }
    };
    let doc = match obj::read(&text) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{path}:{e}");
            return ExitCode::from(1);
        }
    };
    for w in &doc.warnings {
        eprintln!("{path}:{w}");
    }
    for p in &doc.paths {
        let kind = p
            .source
            .as_ref()
            .map_or("?".to_string(), |s| format!("{:?}", s.kind));
        let segments: usize = p.subpaths.iter().map(|s| s.segments.len()).sum();
        eprintln!(
            "{}: {kind}, {segments} segments",
            p.name.as_deref().unwrap_or("(unnamed)")
        );
    }
    match obj::to_string(&doc.paths, &WriteOptions::default()) {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{path}: {e}");
            ExitCode::from(1)
        }
    }
}
