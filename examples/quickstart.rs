//! Quick start: read the Catmull-Rom control points of an OBJ `cardinal` curve, convert every
//! segment to cubic Bezier form, and subdivide the first one.
//!
//! ```text
//! cargo run --example quickstart -- formats/obj/wave.obj
//! ```
//!
//! The vertex scan below is a stand-in that reads only `v x y z` lines; the real OBJ reader
//! (`batten::io::obj`, with the whole free-form grammar) replaces it.

use batten::{Basis, Conversion, CubicBez, DVec3};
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
    let mut points = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        let xyz: Vec<f64> = words.take(3).filter_map(|w| w.parse().ok()).collect();
        match xyz[..] {
            [x, y, z] => points.push(DVec3::new(x, y, z)),
            _ => {
                eprintln!("{path}:{}: expected 'v x y z'", n + 1);
                return ExitCode::from(1);
            }
        }
    }
    if points.len() < 4 {
        eprintln!("{path}: a Catmull-Rom curve needs at least 4 points");
        return ExitCode::from(1);
    }

    let to_bezier = Conversion::new(&Basis::CatmullRom, &Basis::Bezier);
    println!(
        "{path}: {} Catmull-Rom points, {} segments",
        points.len(),
        points.len() - 3
    );
    let mut segments = Vec::new();
    for (i, window) in points.windows(4).enumerate() {
        let g = [window[0], window[1], window[2], window[3]];
        let bez = CubicBez {
            points: to_bezier.apply(&g),
        };
        let p = bez
            .points
            .map(|p| format!("({:.6} {:.6} {:.6})", p.x, p.y, p.z));
        println!("segment {i}: bezier {}", p.join(" "));
        segments.push(bez);
    }
    let (left, right) = segments[0].subdivide(0.5);
    let mid = left.points[3];
    println!(
        "segment 0 split at t = 0.5: midpoint ({:.6} {:.6} {:.6}); left and right halves meet: {}",
        mid.x,
        mid.y,
        mid.z,
        left.points[3] == right.points[0]
    );
    ExitCode::SUCCESS
}
