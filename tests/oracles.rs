//! Bezier evaluation against values published by others, read in place from the external
//! corpus (`$BATTEN_CORPUS/oracles.md`, section A: svgpathtools' `test_path.py` cubic and
//! quadratic examples, upstream tolerance 1e-4; three.js `CubicBezierCurve` tests).

mod common;

use batten::{Bezier, CubicBez, DVec2};
use std::path::PathBuf;

fn corpus() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("BATTEN_CORPUS")?);
    if dir.is_dir() { Some(dir) } else { None }
}

/// Parses `a+bj` / `a-bj` (svgpathtools' complex-number notation) as a point.
fn complex(s: &str) -> Option<DVec2> {
    let s = s.trim().strip_suffix('j')?;
    let split = s.rfind(['+', '-']).filter(|&i| i > 0)?;
    let (re, im) = s.split_at(split);
    Some(DVec2::new(re.parse().ok()?, im.parse().ok()?))
}

#[test]
fn svgpathtools_cubic_examples() {
    let Some(dir) = corpus() else {
        common::corpus_missing("corpus oracle test");
        return;
    };
    let text = std::fs::read_to_string(dir.join("oracles.md")).expect("oracles.md");
    let section = text
        .split("## A.")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("section A in oracles.md");
    let mut rows = 0;
    for line in section
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains('j'))
    {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let ctrl: Vec<DVec2> = cells[0].split(',').filter_map(complex).collect();
        assert_eq!(ctrl.len(), 4, "row {line}");
        let cubic = CubicBez {
            points: [ctrl[0], ctrl[1], ctrl[2], ctrl[3]],
        };
        let any = Bezier::from_slice(&ctrl).unwrap();
        for (cell, t) in cells[1..].iter().zip([0.3, 0.5, 0.9]) {
            let want = complex(cell).expect("expected point");
            assert!((cubic.eval(t) - want).length() <= 1e-4, "{line} at t={t}");
            assert!((any.eval(t) - want).length() <= 1e-4, "{line} at t={t}");
        }
        rows += 1;
    }
    assert_eq!(rows, 9, "the table in section A has nine cubics");

    // The quadratic examples on the line after the table.
    let quad = section
        .lines()
        .find(|l| l.starts_with("Quadratic"))
        .expect("quadratic line");
    for clause in quad.split(';') {
        let Some(start) = clause.find("Q(") else {
            continue;
        };
        let inner = &clause[start + 2..];
        let (ctrl, rest) = inner.split_once(')').unwrap();
        let ctrl: Vec<DVec2> = ctrl.split(',').filter_map(complex).collect();
        let q = Bezier::from_slice(&ctrl).unwrap();
        let mut checked = 0;
        for part in rest.split(',') {
            let Some((t, p)) = part.split_once('→') else {
                continue;
            };
            let t: f64 = t
                .trim()
                .trim_start_matches(':')
                .trim()
                .trim_start_matches("t=")
                .parse()
                .unwrap();
            let want = complex(p.trim().trim_end_matches('.')).unwrap();
            assert!((q.eval(t) - want).length() <= 1e-4, "{clause} at {t}");
            checked += 1;
        }
        assert_eq!(checked, 3, "{clause}");
    }
}

#[test]
fn three_js_cubic_points_and_tangents() {
    // three.js test/unit/src/extras/curves/CubicBezierCurve.tests.js (MIT), as transcribed
    // in the corpus's oracles.md section A: getPoints(4) and getTangent(t).
    let c = CubicBez::new(
        DVec2::new(-10.0, 0.0),
        DVec2::new(-5.0, 15.0),
        DVec2::new(20.0, 15.0),
        DVec2::new(10.0, 0.0),
    );
    let points = [
        (-10.0, 0.0),
        (-3.359375, 8.4375),
        (5.625, 11.25),
        (11.796875, 8.4375),
        (10.0, 0.0),
    ];
    let tangents = [
        (0.316370061632252, 0.9486358543207215),
        (0.838961283088303, 0.5441911111721949),
        (1.0, 0.0),
        (0.47628313192245453, -0.8792919755383518),
        (-0.5546041767829665, -0.8321142992972107),
    ];
    for k in 0..5 {
        let t = k as f64 / 4.0;
        // These values are exact binary fractions: de Casteljau must hit them exactly.
        assert_eq!(c.eval(t), DVec2::new(points[k].0, points[k].1), "t={t}");
        // three.js's Curve.getTangent is a one-sided/central difference with step 1e-4, so
        // its published tangents are only that accurate (at t = 0 it is 1.5e-4 off the
        // exact (15, 45) / |(15, 45)|).
        let d = c.eval_derivative(t).normalize();
        assert!(
            (d - DVec2::new(tangents[k].0, tangents[k].1)).length() <= 1e-3,
            "t={t}"
        );
    }
}

/// svgpathtools' `ArcTest.test_point` arcs in centre form (oracles.md section C): each
/// line gives the radii, centre, start angle and sweep in degrees, and the point at 0.5.
#[test]
fn svgpathtools_arcs_in_centre_form() {
    use batten::Arc;
    let Some(dir) = corpus() else {
        common::corpus_missing("corpus oracle test");
        return;
    };
    let text = std::fs::read_to_string(dir.join("oracles.md")).expect("oracles.md");
    let section = text
        .split("## C.")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("section C in oracles.md");
    let num = |s: &str| -> f64 {
        s.trim()
            .replace('−', "-")
            .trim_end_matches('°')
            .parse()
            .unwrap()
    };
    let cplx = |s: &str| {
        complex(&s.trim().replace('−', "-")).or_else(|| {
            // Pure imaginary ("50j") or pure real ("100+0j" is handled above).
            let t = s.trim().strip_suffix('j')?;
            Some(DVec2::new(0.0, t.parse().ok()?))
        })
    };
    let mut checked = 0;
    for line in section.lines().filter(|l| l.starts_with("- Arc(")) {
        let (args, rest) = line["- Arc(".len()..].split_once("):").unwrap();
        let args: Vec<&str> = args.split(',').map(str::trim).collect();
        let radii = cplx(args[1]).unwrap();
        let start_pt = cplx(args[0]).unwrap_or(DVec2::ZERO);
        let end_pt = cplx(args[5]).unwrap();
        let fields: Vec<&str> = rest.split(';').collect();
        let geo: Vec<&str> = fields[0].split(',').map(str::trim).collect();
        let center = cplx(geo[0].trim_start_matches("center")).unwrap();
        let theta = num(geo[1].trim_start_matches("theta"));
        let delta = num(geo[2].trim_start_matches("delta"));
        let point = cplx(fields[1].split('=').nth(1).unwrap()).unwrap();
        let arc = Arc::in_xy(
            [center.x, center.y],
            [radii.x, radii.y],
            num(args[2]).to_radians(),
            theta.to_radians(),
            delta.to_radians(),
        )
        .unwrap();
        let at = |t: f64| {
            let p = arc.eval(t);
            DVec2::new(p.x, p.y)
        };
        assert!((at(0.5) - point).length() <= 1e-7, "{line}: {:?}", at(0.5));
        assert!((at(0.0) - start_pt).length() <= 1e-9, "{line}: start");
        assert!((at(1.0) - end_pt).length() <= 1e-9, "{line}: end");
        assert_eq!(arc.eval(0.5).z, 0.0);
        checked += 1;
    }
    assert_eq!(checked, 4, "four arcs in section C");
}
