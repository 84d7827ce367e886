//! ezdxf, the independent DXF reader (`tools/dxf_oracle.py`), for the DXF tests.

// `!(x <= bound)` also fails on NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use batten::io::Document;
use batten::{DVec3, Segment};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

/// The Python with ezdxf: `BATTEN_PYTHON`, else `python3`; `None` (said loudly, and a
/// failure in CI) when ezdxf is not importable.
pub fn python() -> Option<String> {
    let py = std::env::var("BATTEN_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import ezdxf"])
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(py);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI: ezdxf is not importable by {py} (.ci/run installs it)"
    );
    eprintln!("!!! ezdxf is not importable by {py}: the DXF oracle tests are skipped");
    None
}

pub fn oracle(py: &str, files: &[PathBuf]) -> Vec<Value> {
    oracle_with(py, &[], files)
}

/// [`oracle`] with options for the script (`--audit`).
pub fn oracle_with(py: &str, options: &[&str], files: &[PathBuf]) -> Vec<Value> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tools/dxf_oracle.py");
    let out = Command::new(py)
        .arg(script)
        .args(options)
        .args(files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

pub fn point(v: &Value) -> DVec3 {
    let c = |i: usize| v[i].as_f64().unwrap();
    DVec3::new(c(0), c(1), c(2))
}

pub fn distance_to_segments(q: DVec3, segs: &[&Segment]) -> f64 {
    segs.iter()
        .map(|s| batten::measure::nearest(*s, q).1)
        .fold(f64::INFINITY, f64::min)
}

/// Compares batten's reading of one file with ezdxf's (the oracle's curves), entity by
/// entity; ezdxf's exact points must lie within `rel` of the drawing size of batten's
/// curves. `Err` says how they differ.
pub fn compare(doc: &Document, theirs: &[Value], rel: f64) -> Result<usize, String> {
    let ours: Vec<_> = doc.paths.iter().collect();
    let kinds = |v: &[Value]| -> Vec<String> {
        v.iter()
            .map(|c| c["type"].as_str().unwrap_or("").to_string())
            .collect()
    };
    // A block scaled unevenly turns a CIRCLE or an ARC into an ELLIPSE in ezdxf's
    // exploded entities; batten keeps the source entity's name.
    let family = |k: &String| match k.as_str() {
        "CIRCLE" | "ARC" | "ELLIPSE" => "conic".to_string(),
        k => k.to_string(),
    };
    let our_kinds: Vec<String> = ours
        .iter()
        .map(|p| {
            p.metadata
                .iter()
                .find(|(k, _)| k == "dxf:entity")
                .map(|(_, v)| v.clone())
                .unwrap_or_default()
        })
        .collect();
    if our_kinds.iter().map(family).collect::<Vec<_>>()
        != kinds(theirs).iter().map(family).collect::<Vec<_>>()
    {
        let count = |v: &[String]| {
            let mut m = std::collections::BTreeMap::new();
            for k in v {
                *m.entry(k.clone()).or_insert(0) += 1;
            }
            m
        };
        return Err(format!(
            "curve entities differ: batten {:?}, ezdxf {:?}",
            count(&our_kinds),
            count(&kinds(theirs))
        ));
    }
    let all: Vec<DVec3> = theirs
        .iter()
        .flat_map(|c| c["on"].as_array().into_iter().flatten().map(point))
        .collect();
    let (lo, hi) = all.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let size = (hi - lo).max_element().max(1e-300);
    for (i, (p, c)) in ours.iter().zip(theirs).enumerate() {
        if c["error"].is_string() {
            continue; // ezdxf cannot build this curve (it errs, batten reads it): no oracle
        }
        let segs: Vec<&Segment> = p.segments().collect();
        let on: Vec<DVec3> = c["on"].as_array().unwrap().iter().map(point).collect();
        let poly: Vec<DVec3> = c["poly"].as_array().unwrap().iter().map(point).collect();
        for q in &on {
            let d = distance_to_segments(*q, &segs);
            if !(d <= rel * size) {
                return Err(format!(
                    "curve {i} ({}): ezdxf's point {q} is {d:e} from batten's curve (size {size:e})",
                    c["type"]
                ));
            }
        }
        // ezdxf flattens within 1e-4 of the curve's own size.
        let own = on.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(l, h), p| (l.min(*p), h.max(*p)),
        );
        let chord = 1e-4 * (own.1 - own.0).max_element() + rel * size;
        for s in &segs {
            for k in 0..=8 {
                let q = s.eval(k as f64 / 8.0);
                let d = batten::measure::distance_to_polyline(q, &poly);
                if !(d <= chord) {
                    return Err(format!(
                        "curve {i} ({}): batten's point {q} is {d:e} from ezdxf's curve (bound {chord:e})",
                        c["type"]
                    ));
                }
            }
        }
    }
    Ok(ours.len())
}

/// Every `.dxf` file of `$BATTEN_CORPUS/dxf/`, sorted; `None` without the corpus.
pub fn corpus_dxf_files() -> Option<Vec<PathBuf>> {
    let root = std::env::var_os("BATTEN_CORPUS").map(PathBuf::from)?;
    let mut files = Vec::new();
    let mut stack = vec![root.join("dxf")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).ok()?.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("dxf")) {
                files.push(p);
            }
        }
    }
    files.sort();
    Some(files)
}
