//! The bodies of the fuzz targets, shared by `cargo fuzz` (fuzz/fuzz_targets/*.rs) and by
//! `tests/fuzz_regressions.rs`, which replays every saved input under `fuzz/regressions/`.
//! Each body must neither panic nor hang on any input; where a cheap invariant holds, it is
//! asserted too.

#![allow(dead_code, clippy::neg_cmp_op_on_partial_ord)]

use batten::continuity::{Continuity, EnforceOptions, Tolerances, enforce};
use batten::fit::{FitOptions, fit};
use batten::io::{gltf, obj, svg};
use batten::{Arc, DVec2, DVec3, Path, RationalBezier, Segment, Subpath};

/// SVG path data: parsing never panics, error offsets lie inside the text, and the stored
/// raw path holds exactly the segments it gives back.
pub fn svg_path_data(data: &[u8]) {
    let d = String::from_utf8_lossy(data);
    let (raw, err) = svg::path_data::parse_raw(&d);
    if let Some(e) = err {
        assert!(e.offset <= d.len(), "offset {} past {}", e.offset, d.len());
    }
    assert!(raw.iter().collect::<svg::path_data::RawPath>() == raw);
    let abs = svg::path_data::absolutize(&raw);
    let _ = svg::subpaths_from(&abs);
}

/// Whole SVG documents, strict and lenient: when strict succeeds, lenient gives the same.
pub fn svg_document(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let strict = svg::read(text, &svg::ReadOptions::strict(true));
    let lenient = svg::read(text, &svg::ReadOptions::strict(false));
    if let (Ok(s), Ok(l)) = (&strict, &lenient) {
        assert_eq!(s.paths, l.paths);
    }
    if strict.is_ok() {
        assert!(lenient.is_ok());
    }
}

/// The CSS and DTD paths of the SVG reader: the input up to its first 0xFF byte is an
/// internal DTD subset, the rest a style sheet (also given as a `style` attribute) over a
/// document that uses entities, classes, ids, `<use>`, `<switch>` and a nested viewport.
/// Strict and lenient agree where strict succeeds; the frame's map is finite.
pub fn svg_css_dtd(data: &[u8]) {
    let cut = data.iter().position(|&b| b == 0xFF).unwrap_or(data.len());
    let dtd = String::from_utf8_lossy(&data[..cut]).replace(']', " ");
    let css = String::from_utf8_lossy(&data[(cut + 1).min(data.len())..]).replace(['<', '&'], " ");
    let attr = css.replace(['"', '\''], " ");
    let text = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n{dtd}\n<!ENTITY batten \"M0 0 L1 1\">\n]>\n\
         <svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"10mm\" viewBox=\"0 0 20 20\">\n\
         <style>{css}</style>\n\
         <g id=\"g\" class=\"a b\" style=\"{attr}\"><path id=\"p\" class=\"c\" d=\"&batten;\"/>\
         <rect class=\"a\" x=\"1\" y=\"1\" width=\"50%\" height=\"2em\" transform-origin=\"center\" transform=\"rotate(30)\"/></g>\n\
         <switch><path systemLanguage=\"en\" d=\"M1 1 L2 2\"/><path d=\"M2 2 L3 3\"/></switch>\n\
         <svg x=\"5\" width=\"5\" height=\"5\" viewBox=\"0 0 1 1\"><use xlink:href=\"#g\"/></svg>\n\
         <symbol id=\"s\" viewBox=\"0 0 2 2\"><circle r=\"1\"/></symbol><use href=\"#s\" width=\"4\" height=\"4\"/>\n\
         </svg>"
    );
    svg_document(text.as_bytes());
    if let Ok(doc) = svg::read(&text, &svg::ReadOptions::default()) {
        let m = doc.frame.to_model;
        assert!(m.matrix2.is_finite() && m.translation.is_finite(), "{m:?}");
        let _ = svg::to_string(&doc.paths, &doc.frame, &svg::WriteOptions::default());
    }
}

/// DXF bytes (ASCII or binary), strict and lenient: when strict succeeds, lenient gives
/// the same paths; what is read writes to SVG, OBJ and DXF (R2000 and R12), and batten
/// reads its own DXF back strictly.
pub fn dxf(data: &[u8]) {
    let strict = batten::io::dxf::read(
        data,
        &batten::io::dxf::ReadOptions::default().with_strict(true),
    );
    let lenient = batten::io::dxf::read(data, &batten::io::dxf::ReadOptions::default());
    if let (Ok(s), Ok(l)) = (&strict, &lenient) {
        assert_eq!(s.paths, l.paths);
    }
    if strict.is_ok() {
        assert!(lenient.is_ok());
    }
    if let Ok(doc) = lenient {
        let _ = svg::to_string(
            &doc.paths,
            &doc.frame,
            &svg::WriteOptions::default().with_approximate(Some(1e-3)),
        );
        let _ = obj::to_string(&doc.paths, &doc.frame, &obj::WriteOptions::default());
        dxf_back(&doc.paths, &doc.frame);
    }
}

/// OBJ text (or bytes).
pub fn obj(data: &[u8]) {
    if let Ok(doc) = obj::read_bytes(data) {
        let _ = obj::to_string(&doc.paths, &doc.frame, &obj::WriteOptions::default());
    }
}

/// glTF JSON (external buffers are refused: no base directory).
pub fn gltf_json(data: &[u8]) {
    let _ = gltf::read(data, &gltf::ReadOptions::default());
}

/// GLB: the input as it is, and framed as a GLB file whose JSON chunk is the input up to
/// its first 0xFF byte and whose BIN chunk is the rest.
pub fn glb(data: &[u8]) {
    let _ = gltf::read(data, &gltf::ReadOptions::default());
    let cut = data.iter().position(|&b| b == 0xFF).unwrap_or(data.len());
    let (json, bin) = (&data[..cut], &data[(cut + 1).min(data.len())..]);
    let pad = |n: usize| (4 - n % 4) % 4;
    let (jl, bl) = (json.len() + pad(json.len()), bin.len() + pad(bin.len()));
    let mut g = b"glTF".to_vec();
    g.extend(2u32.to_le_bytes());
    g.extend(((12 + 8 + jl + 8 + bl) as u32).to_le_bytes());
    g.extend((jl as u32).to_le_bytes());
    g.extend(b"JSON");
    g.extend(json);
    g.resize(g.len() + pad(json.len()), b' ');
    g.extend((bl as u32).to_le_bytes());
    g.extend(b"BIN\0");
    g.extend(bin);
    g.resize(g.len() + pad(bin.len()), 0);
    let _ = gltf::read(&g, &gltf::ReadOptions::default());
}

/// The drawing's magnitude: its control points (basis changes round relative to them, so a
/// curve with one control point at 1e120 has end points only good to about 1e104), and for
/// arcs their centre and radii, because an arc's end points come from its centre form and
/// are only as precise as that is (a few ulps of `|centre| + radius`; exact end points in
/// `Arc` would remove this).
fn scale(paths: &[Path]) -> f64 {
    paths
        .iter()
        .flat_map(|p| p.segments())
        .map(|s| match s {
            Segment::Arc(a) => a.center.abs().max_element() + a.u.length() + a.v.length(),
            s => s
                .control_points()
                .unwrap_or_default()
                .iter()
                .map(|p| p.abs().max_element())
                .fold(0.0, f64::max),
        })
        .fold(1.0, f64::max)
}

/// Same structure and end points within `rel` of the drawing's magnitude.
fn same_shape(a: &[Path], b: &[Path], rel: f64, what: &str) {
    let s = scale(a);
    if !(s < 1e100) {
        return;
    }
    let ends = |ps: &[Path]| -> Vec<(DVec3, DVec3)> {
        ps.iter()
            .flat_map(|p| p.segments())
            .map(|s| (s.start(), s.end()))
            .collect()
    };
    let (ea, eb) = (ends(a), ends(b));
    assert_eq!(ea.len(), eb.len(), "{what}: segment count");
    for ((p, q), (r, t)) in ea.iter().zip(&eb) {
        assert!(
            (*p - *r).length() <= rel * s && (*q - *t).length() <= rel * s,
            "{what}: {p} {q} vs {r} {t}"
        );
    }
}

/// Parse, write, parse again, compare: SVG path data through the SVG writer, and OBJ
/// through the OBJ writer in each path's own type.
/// Writes the paths as DXF R2000 and R12; what is written must read back strictly. R12
/// flattens at 1e-6 of the paths' scale: at the absolute default (1e-3) a 44-byte elliptic
/// arc spanning 68,050 units takes about 40,000 chords (2 MB of R12), 0.07 s in a release
/// build but over the 1 s limit under the fuzzer's instrumentation (kept in
/// regressions/roundtrip).
fn dxf_back(paths: &[Path], frame: &batten::io::Frame) {
    use batten::io::dxf;
    for v in [dxf::Version::R2000, dxf::Version::R12] {
        let mut opts = dxf::WriteOptions::version(v);
        opts.tolerance = (scale(paths) * 1e-6).max(1e-3);
        if let Ok((text, _)) = dxf::to_string(paths, frame, &opts) {
            let strict = dxf::ReadOptions::default().with_strict(true);
            dxf::read(text.as_bytes(), &strict)
                .unwrap_or_else(|e| panic!("batten cannot read its own DXF ({v:?}): {e}\n{text}"));
        }
    }
}

/// Writes the paths as GLB; what is written must read back strictly, with the same
/// segments' ends up to f32 where nothing was approximated (lines and Beziers up to cubic).
fn gltf_back(paths: &[Path], frame: &batten::io::Frame) {
    let opts = gltf::WriteOptions::default().with_tolerance((scale(paths) * 1e-6).max(1e-3));
    let Ok(out) = gltf::write(paths, frame, &opts) else {
        return;
    };
    let back = gltf::read(&out.main, &gltf::ReadOptions::default().with_strict(true))
        .unwrap_or_else(|e| panic!("batten cannot read its own GLB: {e}"));
    let exact = paths.iter().flat_map(|p| p.segments()).all(|s| match s {
        Segment::Line(_) => true,
        Segment::Bezier(b) => b.degree() <= 3,
        _ => false,
    });
    if exact && frame.is_model() {
        same_shape(paths, &back.paths, 1e-6, "glb");
    }
}

pub fn roundtrip(data: &[u8]) {
    let d = String::from_utf8_lossy(data);
    let (raw, _) = svg::path_data::parse_raw(&d);
    let subs = svg::subpaths_from(&svg::path_data::absolutize(&raw));
    let finite = subs
        .iter()
        .flat_map(|s| &s.segments)
        .all(|s| s.start().is_finite() && s.end().is_finite());
    if !subs.is_empty() && finite {
        let paths = vec![Path::new(subs)];
        if let Ok((text, _)) =
            svg::to_string(&paths, &svg::user_space(), &svg::WriteOptions::default())
        {
            let back = svg::read(&text, &svg::ReadOptions::strict(true))
                .unwrap_or_else(|e| panic!("batten cannot read its own SVG: {e}\n{text}"));
            same_shape(&paths, &back.paths, 1e-9, "svg");
        }
        dxf_back(&paths, &svg::user_space());
        gltf_back(&paths, &batten::io::Frame::default());
    }
    if let Ok(doc) = obj::read_bytes(data) {
        let opts = obj::WriteOptions::default().with_curve_type(obj::CurveType::Source);
        if let Ok(text) = obj::to_string(&doc.paths, &doc.frame, &opts) {
            let back = obj::read(&text)
                .unwrap_or_else(|e| panic!("batten cannot read its own OBJ: {e}\n{text}"));
            same_shape(&doc.paths, &back.paths, 1e-6, "obj");
            gltf_back(&doc.paths, &doc.frame);
            // B-splines come back as they were read: degree, knots, weights, points.
            for (a, b) in doc
                .paths
                .iter()
                .flat_map(|p| p.segments())
                .zip(back.paths.iter().flat_map(|p| p.segments()))
            {
                if let (Segment::BSpline(x), Segment::BSpline(y)) = (a, b) {
                    assert_eq!(x, y, "obj: a B-spline changed through write and read");
                }
            }
        }
    }
}

/// Points from bytes: the first byte picks raw f64 bits (NaN, infinities, subnormals and
/// all) or small integers on a grid (repeats, folds, collinear runs).
fn points(data: &[u8]) -> Vec<DVec3> {
    let Some((&mode, rest)) = data.split_first() else {
        return Vec::new();
    };
    if mode & 1 == 0 {
        rest.chunks_exact(16)
            .map(|c| {
                let x = f64::from_le_bytes(c[..8].try_into().unwrap_or([0; 8]));
                let y = f64::from_le_bytes(c[8..].try_into().unwrap_or([0; 8]));
                DVec3::new(x, y, 0.0)
            })
            .collect()
    } else {
        rest.chunks_exact(2)
            .map(|c| DVec3::new((c[0] as i8) as f64, (c[1] as i8) as f64, 0.0))
            .collect()
    }
}

/// Fitting, enforcement and filling on arbitrary point sets.
pub fn fit_enforce(data: &[u8]) {
    let pts = points(data);
    let mode = data.first().copied().unwrap_or(0);
    let closed = mode & 2 != 0;
    let tol = [1e-6, 1e-3, 0.1, 1.0, 10.0][(mode as usize >> 2) % 5];
    if let Ok(f) = fit(
        &pts,
        closed,
        &FitOptions::default()
            .with_tolerance(tol)
            .with_free_ends(mode & 0x80 != 0),
    ) {
        assert!(f.max_error <= tol, "fit error {} over {tol}", f.max_error);
        for s in &f.subpath().segments {
            for c in s.control_points().unwrap_or_default() {
                assert!(c.is_finite(), "non-finite control point {c}");
            }
        }
    }
    if pts.len() >= 2 && pts.iter().all(|p| p.is_finite()) {
        let segs: Vec<Segment> = pts
            .windows(2)
            .map(|w| Segment::Line([w[0], w[1]]))
            .collect();
        let mut sub = Subpath::new(segs, closed);
        let opts = EnforceOptions::default()
            .with_bend_lines(mode & 0x40 != 0)
            .with_tolerances(Tolerances::for_size(1.0));
        for level in [Continuity::C0, Continuity::G1, Continuity::C1] {
            let _ = enforce(&mut sub, level, &opts);
        }
        // Mixed chains: lines, arcs, quadratics, cubics and conics from the same points,
        // the kind of each from the data; enforcement must not panic, and what it gives
        // is finite where the input was and changes nothing when run again.
        let mut segs = Vec::new();
        let mut i = 0;
        while i + 1 < pts.len() {
            let pick = data.get(1 + i).copied().unwrap_or(0);
            let (a, b) = (pts[i], pts[i + 1]);
            let (seg, used) = match pick % 5 {
                1 => {
                    let r = a.distance(b) * (0.5 + f64::from(pick >> 3) / 8.0);
                    let arc = Arc::from_svg_endpoint(
                        [a.x, a.y],
                        [r, r * 0.7],
                        f64::from(pick),
                        pick & 8 != 0,
                        pick & 16 != 0,
                        [b.x, b.y],
                    );
                    (arc.map(Segment::Arc), 1)
                }
                2 if i + 2 < pts.len() => (Segment::bezier(vec![a, b, pts[i + 2]]).ok(), 2),
                3 if i + 3 < pts.len() => {
                    (Segment::bezier(vec![a, b, pts[i + 2], pts[i + 3]]).ok(), 3)
                }
                4 if i + 2 < pts.len() => (
                    RationalBezier::new(
                        &[a, b, pts[i + 2]],
                        &[1.0, 0.1 + f64::from(pick) / 32.0, 1.0],
                    )
                    .ok()
                    .map(Segment::Rational),
                    2,
                ),
                _ => (Some(Segment::Line([a, b])), 1),
            };
            segs.push(seg.unwrap_or(Segment::Line([a, pts[i + used]])));
            i += used;
        }
        let sub = Subpath::new(segs, closed);
        for level in [Continuity::G1, Continuity::C1] {
            let mut s = sub.clone();
            if let Ok(first) = enforce(&mut s, level, &opts) {
                for seg in &s.segments {
                    for c in seg.control_points().unwrap_or_default() {
                        assert!(c.is_finite(), "enforce gave {c}");
                    }
                }
                // On the small grid (mode bit 0), enforcing again changes nothing.
                if mode & 1 != 0 {
                    let mut again = s.clone();
                    let second = enforce(&mut again, level, &opts).unwrap();
                    assert!(
                        second.changed.is_empty(),
                        "not idempotent at {level:?}: {second:?}\nINPUT {sub:?}\nFIRST {first:?} {s:?}"
                    );
                }
            }
        }
        let poly = Path::new(vec![Subpath::new(
            pts.windows(2)
                .map(|w| Segment::Line([w[0], w[1]]))
                .collect(),
            true,
        )]);
        let _ = batten::fill::fill_path(&poly, tol);
    }
}

/// A B-spline from bytes: degree, point count, knot steps (zero steps make multiplicities),
/// coordinates and weights; the first byte's bit 0 picks raw f64 bits (NaN, infinities,
/// subnormals, huge) over small grid values.
fn bspline_from(data: &[u8]) -> Option<batten::BSpline<DVec2>> {
    let (&mode, rest) = data.split_first()?;
    let (&deg, rest) = rest.split_first()?;
    let (&count, rest) = rest.split_first()?;
    let p = 1 + deg as usize % 8;
    let n = p + 1 + count as usize % 12;
    let raw = mode & 1 == 0;
    let mut bytes = rest.iter().copied();
    let mut value = |small: f64| -> f64 {
        if raw {
            let mut b = [0u8; 8];
            for x in &mut b {
                *x = bytes.next().unwrap_or(0);
            }
            f64::from_le_bytes(b)
        } else {
            bytes.next().map_or(small, |b| (b as i8) as f64)
        }
    };
    let mut knots = Vec::with_capacity(n + p + 1);
    let mut k = 0.0;
    for _ in 0..n + p + 1 {
        k += (value(1.0).abs() % 4.0) * 0.25;
        knots.push(k);
    }
    let pts: Vec<DVec2> = (0..n).map(|_| DVec2::new(value(0.0), value(0.0))).collect();
    let weights = (mode & 2 != 0).then(|| (0..n).map(|_| value(1.0).abs() % 8.0).collect());
    batten::BSpline::new(p, knots, pts, weights).ok()
}

/// Every B-spline operation on arbitrary (valid) B-splines: no panic, and conversions that
/// must keep the curve keep it.
pub fn bspline(data: &[u8]) {
    let Some(c) = bspline_from(data) else {
        return;
    };
    let (lo, hi) = c.domain();
    let size = c.hull_size();
    let sane = size.is_finite() && size < 1e100 && (hi - lo) > 1e-100;
    let pieces = c.rational_pieces();
    assert_eq!(
        pieces.len() + 1,
        c.breakpoints().len(),
        "one piece per span"
    );
    for i in 0..=8 {
        let u = lo + (hi - lo) * i as f64 / 8.0;
        let _ = c.derivatives(u, 3);
        if let Ok(r) = c.insert_knot(u, 1) {
            if sane && c.eval(u).is_finite() {
                let d = r.eval(u).distance(c.eval(u));
                assert!(
                    d <= 1e-6 * size.max(1.0),
                    "insertion moved the curve by {d}"
                );
            }
            let _ = r.remove_knots(1e-9 * size);
        }
        let _ = c.split_at(u);
    }
    let _ = c.eval(lo - 1.0);
    let _ = c.eval(hi + 1.0);
    let _ = c.clamped();
    let _ = c.reversed();
    let _ = c.elevate(1);
    let _ = c.knot_continuity();
    let _ = c.bounds();
    let lifted = batten::BSpline::new(
        c.degree(),
        c.knots().to_vec(),
        c.points().iter().map(|p| p.extend(0.0)).collect(),
        c.weights().map(|w| w.to_vec()),
    );
    let Ok(lifted) = lifted else {
        panic!("a valid 2D B-spline is valid in 3D");
    };
    let seg = Segment::BSpline(lifted);
    let _ = batten::measure::exact_cubic_or_arc(&seg);
    if sane {
        let _ = batten::measure::cubic_or_arc(&seg, 1e-3 * size.max(1e-9));
    }
}

/// Flattens one Bezier curve and checks what it promises: the polyline starts at the curve's
/// start and ends at its end, and no point of the curve (512 samples, evaluated by de
/// Casteljau, not by the flattener's power form) lies farther from it than the tolerance.
/// Checked where the numbers are sane: a finite curve of size within [1e-30, 1e30] and a
/// tolerance from 1e-6 of its size up, so that the polyline stays short enough to measure.
///
/// The work is bounded first as [`batten::Subpath::flatten_bounded`] bounds it, by
/// [`batten::measure::flatten_estimate`] (here at 10^5 chords): a tolerance of 1e-115 on
/// a curve 1e304 wide asks for some 1e209 chords, and flattening takes that long. The count
/// must then be at most twice the estimate and two: the estimate is the count of uniform
/// steps, which the cubic's planned chords can pass where the curve runs back along a
/// chord, and the hull steps of higher degrees by about a quarter (a quartic: 64 chords,
/// estimated 51).
fn flatten_checked<V: batten::Vector>(points: &[V], tol: f64) {
    let lifted: Vec<DVec3> = points
        .iter()
        .map(|p| {
            DVec3::new(
                p.coord(0),
                p.coord(1),
                if V::DIM > 2 { p.coord(2) } else { 0.0 },
            )
        })
        .collect();
    // Bezier::from_slice refuses points that are not finite (which flatten at once).
    let estimate = batten::Bezier::from_slice(&lifted).map_or(f64::INFINITY, |b| {
        batten::measure::flatten_estimate(&Segment::Bezier(b), tol)
    });
    let finite = points.iter().all(|p| p.is_finite_vec());
    if finite && tol > 0.0 && !(estimate <= 1e5) {
        return;
    }
    let mut out = vec![points[0]];
    batten::measure::flatten_bezier(points, tol, &mut out);
    if let &[a, b, c, d] = points {
        // Many cubics at once (three blocks' lanes of the same cubic): each as one.
        let (mut many, mut ends) = (vec![a], Vec::new());
        batten::measure::flatten_cubics(&[[a, b, c, d]; 11], tol, &mut many, Some(&mut ends));
        let bits = |p: &V| {
            (0..V::DIM)
                .map(|k| p.coord(k).to_bits())
                .collect::<Vec<_>>()
        };
        let one = &out[1..];
        assert_eq!(ends.len(), 11);
        for (i, &end) in ends.iter().enumerate() {
            let got = &many[1 + i * one.len()..end];
            assert!(
                got.len() == one.len() && got.iter().zip(one).all(|(g, w)| bits(g) == bits(w)),
                "flatten_cubics differs from flatten_bezier on cubic {i}: {points:?} at {tol}"
            );
        }
    }
    let last = *points.last().expect("points");
    assert!(out.len() >= 2, "the end point is always appended");
    // The work stays within the estimate at every magnitude and tolerance.
    let chords = (out.len() - 1) as f64;
    assert!(
        chords <= 2.0 * estimate + 2.0,
        "{chords} chords, estimated {estimate}: {points:?} at {tol}"
    );
    let size = points
        .iter()
        .map(|p| p.distance(points[0]))
        .fold(0.0, f64::max);
    // The tolerance is checked where it is above the rounding of the coordinates (64 ulps of
    // the largest): below it no vertex is representable that close, and the flattener
    // stops at that rounding (flatten_piece).
    let largest = points.iter().fold(0.0f64, |m, p| m.max(p.max_abs()));
    if !(finite
        && (1e-30..=1e30).contains(&size)
        && tol >= 1e-6 * size
        && tol <= 1e30
        && tol >= 64.0 * f64::EPSILON * largest)
    {
        return;
    }
    assert!(
        out.last().is_some_and(|p| *p == last),
        "the polyline ends at the curve's end"
    );
    assert!(
        out.iter().all(|p| p.is_finite_vec()),
        "a finite curve flattens finitely"
    );
    if out.len() > 20_000 {
        return;
    }
    let curve = batten::Bezier::from_slice(points).expect("2 to 6 points");
    let slack = tol * 1e-9 + size * 1e-12;
    for i in 0..=512 {
        let p = curve.eval(i as f64 / 512.0);
        let d = batten::measure::distance_to_polyline(p, &out);
        assert!(
            d <= tol + slack,
            "sample {i} of 512 is {d} from the polyline, tol {tol}: {points:?}"
        );
    }
}

/// An elliptic arc flattened (the four-at-a-time chords with AVX2, else the portable ones):
/// no panic, the chords within a multiple of `flatten_estimate` and the sweep, finite
/// vertices for a finite arc, on the ellipse (its implicit equation to 1e-6, where
/// its radii are within 1e6 of each other), and the last one the arc's end.
fn flatten_arc_checked(
    center: [f64; 2],
    radii: [f64; 2],
    rotation: f64,
    start: f64,
    sweep: f64,
    tol: f64,
) {
    let Ok(arc) = Arc::in_xy(center, radii, rotation, start, sweep) else {
        return;
    };
    let estimate = batten::measure::flatten_estimate(&Segment::Arc(arc), tol);
    if !(estimate <= 1e5) || !(tol > 0.0) {
        return;
    }
    let mut out: Vec<DVec3> = vec![arc.eval(0.0)];
    batten::measure::flatten(&arc, tol, &mut out);
    // Lengths scaled by the largest coordinate first: `u . u` of a radius under 1e-154 is
    // subnormal, with a few bits left.
    let norm = |w: DVec3| {
        let m = w.abs().max_element();
        if m > 0.0 { m * (w / m).length() } else { 0.0 }
    };
    let (ru, rv) = (norm(arc.u), norm(arc.v));
    let size = ru.max(rv);
    let round = size * 1e-6 < ru.min(rv);
    // A generous multiple of the estimate (the circle of the larger radius), with room for
    // chords halved around the sharp ends of thin ellipses; but no runaway, however thin
    // the ellipse (one of radii 4.7e-10 and 2.3e-23 took 2^20 chords where one does, until
    // the plan's tangent lengths were kept above the least one).
    let chords = (out.len() - 1) as f64;
    assert!(
        chords <= 16.0 * (estimate + sweep.abs()) + 16.0,
        "{chords} chords, estimated {estimate}: {arc:?} at {tol}"
    );
    if !(round && size.is_finite() && arc.center.is_finite()) {
        return;
    }
    assert!(out.iter().all(|p| p.is_finite()), "{arc:?} at {tol}");
    assert_eq!(out.last(), Some(&arc.eval(1.0)), "{arc:?} at {tol}");
    // On the ellipse where the centre's rounding is not larger than the radii, and the
    // radii are normal numbers with room to spare: a vertex of subnormal coordinates is on
    // a grid of 4.9e-324, 3.5e-7 of a radius of 1.4e-317 (one such read 1.5e-6 off). The
    // offsets along the axes are taken on unit axes: `d . u / |u|^2` squares the radius,
    // which below 1e-154 is subnormal (a circle of radius 3.4e-161 read a vertex 0.36 %
    // off).
    if arc.center.abs().max_element() * 1e-9 < ru.min(rv) && ru.min(rv) >= 1e-300 {
        let (eu, ev) = (arc.u / ru, arc.v / rv);
        for p in &out {
            let d = *p - arc.center;
            let (x, y) = (d.dot(eu) / ru, d.dot(ev) / rv);
            let e = x * x + y * y - 1.0;
            assert!(
                e.abs() <= 1e-6,
                "vertex {p} off the ellipse by {e}: {arc:?} at {tol}"
            );
        }
    }
}

/// Flattening of Bezier curves of degree 1 to 5, in 2D and 3D, from raw f64 bits or a
/// small grid, at a tolerance relative to the curve's size (a byte picks 10^-k): no panic,
/// and the tolerance kept ([`flatten_checked`]); the first seven values also as an elliptic
/// arc ([`flatten_arc_checked`]).
pub fn flatten(data: &[u8]) {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let Some((&tb, rest)) = rest.split_first() else {
        return;
    };
    let degree = 1 + (head >> 1) as usize % 5;
    let three = head & 0x40 != 0;
    let values: Vec<f64> = if head & 1 == 0 {
        rest.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect()
    } else {
        rest.iter().map(|&b| (b as i8) as f64).collect()
    };
    let dim = if three { 3 } else { 2 };
    if values.len() < (degree + 1) * dim {
        return;
    }
    let size = values[..(degree + 1) * dim]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    // 10^-(0..=6) of the size; a byte of 0xff gives a tolerance from the raw bits instead.
    let tol = if tb == 0xff {
        values.get((degree + 1) * dim).copied().unwrap_or(0.0)
    } else {
        size.max(1e-300) * 10f64.powi(-((tb % 7) as i32))
    };
    if let [cx, cy, rx, ry, rotation, start, sweep, ..] = values[..] {
        flatten_arc_checked([cx, cy], [rx, ry], rotation, start, sweep, tol);
    }
    if three {
        let p: Vec<DVec3> = values
            .chunks_exact(3)
            .take(degree + 1)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        flatten_checked(&p, tol);
    } else {
        let p: Vec<DVec2> = values
            .chunks_exact(2)
            .take(degree + 1)
            .map(|c| DVec2::new(c[0], c[1]))
            .collect();
        flatten_checked(&p, tol);
    }
}
