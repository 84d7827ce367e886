//! Writes the large generated drawings that `benches/report.sh` times the command line on
//! (issue 17): `obj FILE` a 45 MB OBJ of 2,000 wavy polylines of 552 points (1.1 million
//! joints), `svg FILE` a 13 MB SVG of 100,000 paths (half polylines, half cubic curves).
//! The same seed gives the same bytes on every machine.

use std::fmt::Write as _;
use std::io::Write as _;

#[path = "../tests/common/mod.rs"]
mod common;
use common::Rng;

fn obj(rng: &mut Rng) -> String {
    let (lines, points) = (2000, 552);
    let mut s = String::with_capacity(46 << 20);
    s.push_str("# batten scale input: 2000 polylines of 552 points\n");
    for l in 0..lines {
        let (x0, y0) = (rng.unit() * 1000.0, rng.unit() * 1000.0);
        let (a, f) = (1.0 + rng.unit() * 5.0, 0.05 + rng.unit() * 0.2);
        for k in 0..points {
            let t = k as f64;
            let jitter = (rng.unit() - 0.5) * 1e-3;
            let _ = writeln!(
                s,
                "v {:.6} {:.6} {:.6}",
                x0 + t * 0.5,
                y0 + a * (f * t).sin() + jitter,
                (l % 7) as f64 * 0.25
            );
        }
        s.push('l');
        for k in 0..points {
            let _ = write!(s, " {}", l * points + k + 1);
        }
        s.push('\n');
    }
    s
}

fn svg(rng: &mut Rng) -> String {
    let paths = 100_000;
    let mut s = String::with_capacity(14 << 20);
    s.push_str(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1000mm\" height=\"1000mm\" \
         viewBox=\"0 0 1000 1000\">\n",
    );
    // Strokes of about 20 mm anywhere on a 1 m sheet, as in a map or a sheet of text.
    let r2 = |x: f64| (x * 100.0).round() / 100.0;
    for p in 0..paths {
        let (x0, y0) = (rng.unit() * 980.0 + 10.0, rng.unit() * 980.0 + 10.0);
        let mut c = |k: usize| {
            let (dx, dy) = (rng.unit() - 0.5, rng.unit() - 0.5);
            let f = 4.0 * k as f64;
            format!("{} {}", r2(x0 + f * dx), r2(y0 + f * dy))
        };
        let _ = write!(s, "<path id=\"p{p}\" d=\"M{}", c(0));
        if p % 2 == 0 {
            for k in 1..6 {
                let _ = write!(s, "L{}", c(k));
            }
        } else {
            let _ = write!(s, "C{} {} {}", c(1), c(2), c(3));
            let _ = write!(s, "S{} {}", c(4), c(5));
        }
        s.push_str("\" fill=\"none\" stroke=\"black\"/>\n");
    }
    s.push_str("</svg>\n");
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let text = match args.first().map(String::as_str) {
        Some("obj") => obj(&mut rng),
        Some("svg") => svg(&mut rng),
        _ => {
            eprintln!("usage: scale_inputs obj|svg FILE");
            std::process::exit(2);
        }
    };
    let Some(file) = args.get(1) else {
        eprintln!("usage: scale_inputs obj|svg FILE");
        std::process::exit(2);
    };
    let mut f = std::fs::File::create(file).expect("create the output file");
    f.write_all(text.as_bytes()).expect("write the output file");
}
