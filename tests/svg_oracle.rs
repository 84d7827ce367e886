//! svgtypes as an oracle for the path-data grammar: random path strings full of the
//! grammar's traps, parsed by both; absolute segments must agree within 1e-9 and both must
//! agree on which strings are errors. Arcs are compared after svgtypes' conversion to
//! cubics (kurbo, tolerance 0.1): the cubics must end where our arc ends and stay on it.

use batten::io::svg::path_data::{AbsSegment, absolutize, parse_raw};
use batten::measure::nearest;
use batten::{Arc, DVec3, Segment};
use proptest::prelude::*;
use svgtypes::{SimplePathSegment, SimplifyingPathParser};

/// A number as the grammar allows it to be written, in one of several forms.
fn number() -> impl Strategy<Value = String> {
    (0u8..8, -500i32..500, 0u32..1000, -5i32..5).prop_map(|(form, i, f, e)| match form {
        0 => i.to_string(),
        1 => format!("{i}.{f}"),
        2 => format!("{}.{f}", if i < 0 { "-" } else { "" }),
        3 => format!("+{}", i.abs()),
        4 => format!("{i}e{e}"),
        5 => format!("{i}.{f}E+{}", e.abs()),
        6 => format!("{}.", i),
        _ => format!("{i}.{f}e-{}", e.abs()),
    })
}

fn sep() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![" ", ",", " , ", "\t", "\n", " ", ""])
}

fn segment() -> impl Strategy<Value = String> {
    (
        prop::sample::select(vec![
            'M', 'm', 'L', 'l', 'H', 'h', 'V', 'v', 'C', 'c', 'S', 's', 'Q', 'q', 'T', 't', 'A',
            'a', 'Z', 'z',
        ]),
        prop::collection::vec((number(), sep()), 7),
        (any::<bool>(), any::<bool>(), any::<bool>()),
        0u8..3,
        -720i32..720,
        (1u32..5000, 1u32..5000),
    )
        .prop_map(
            |(c, nums, (large, sweep, packed), repeats, rot, (rx, ry))| {
                // Arc rotations stay within two turns: kurbo reduces the angle only after
                // converting it to radians, so beyond that its end points drift by more than
                // the comparison allows (a precision limit of the oracle, not a grammar case).
                let mut nums = nums;
                // Radii likewise stay moderate (0.1 to 500): on extremely eccentric ellipses kurbo's
                // cubic approximation strays past its own tolerance.
                if c.eq_ignore_ascii_case(&'A') {
                    nums[2].0 = rot.to_string();
                    nums[0].0 = format!("{}", rx as f64 / 10.0);
                    nums[1].0 = format!("{}", ry as f64 / 10.0);
                }
                let count = match c.to_ascii_uppercase() {
                    'M' | 'L' | 'T' => 2,
                    'H' | 'V' => 1,
                    'C' => 6,
                    'S' | 'Q' => 4,
                    'A' => 7,
                    _ => 0,
                };
                let mut s = String::new();
                s.push(c);
                for r in 0..=repeats.min(if count == 0 { 0 } else { 2 }) {
                    if r > 0 {
                        s.push(' ');
                    }
                    for (k, (n, sp)) in nums.iter().take(count).enumerate() {
                        if c.eq_ignore_ascii_case(&'A') && (k == 3 || k == 4) {
                            s.push(if (k == 3 && large) || (k == 4 && sweep) {
                                '1'
                            } else {
                                '0'
                            });
                            if !packed {
                                s.push(' ');
                            }
                            continue;
                        }
                        // A separator is only optional where the next number cannot run into
                        // this one; keep at least a space otherwise.
                        let sp = if sp.is_empty() && !n.starts_with(['-', '+', '.']) {
                            " "
                        } else {
                            sp
                        };
                        if k > 0 || r > 0 {
                            s.push_str(sp);
                        }
                        s.push_str(n);
                    }
                }
                s
            },
        )
}

fn path_string() -> impl Strategy<Value = String> {
    (
        number(),
        number(),
        prop::collection::vec((segment(), sep()), 0..8),
        any::<bool>(),
        0usize..400,
        0u8..10,
    )
        .prop_map(|(x, y, segs, rel, cut, trunc)| {
            let mut s = format!("{}{x} {y}", if rel { 'm' } else { 'M' });
            for (seg, sp) in segs {
                s.push_str(if sp.is_empty() { " " } else { sp });
                s.push_str(&seg);
            }
            if trunc == 0 {
                let mut c = cut.min(s.len());
                while !s.is_char_boundary(c) {
                    c -= 1;
                }
                s.truncate(c);
            }
            s
        })
}

fn close(a: [f64; 2], x: f64, y: f64, scale: f64) -> bool {
    (a[0] - x).abs() <= 1e-9 * scale && (a[1] - y).abs() <= 1e-9 * scale
}

/// Compares our absolute segments with svgtypes'; returns a description of the first
/// disagreement.
fn compare(d: &str) -> Result<(), String> {
    let (raw, our_err) = parse_raw(d);
    // svgtypes rejects a comma after an arc flag, which the grammar allows (see the named
    // test); with the commas as spaces the two must agree.
    if our_err.is_none() && d.contains(',') && SimplifyingPathParser::from(d).any(|s| s.is_err()) {
        let spaced = d.replace(',', " ");
        if SimplifyingPathParser::from(spaced.as_str()).all(|s| s.is_ok()) {
            return compare(&spaced);
        }
    }
    let ours = absolutize(&raw);
    let mut theirs = Vec::new();
    let mut their_err = false;
    for s in SimplifyingPathParser::from(d) {
        match s {
            Ok(s) => theirs.push(s),
            Err(_) => {
                their_err = true;
                break;
            }
        }
    }
    let departure = our_err.and_then(|e| known_departure(d, e.offset));
    if our_err.is_some() != their_err && departure.is_none() {
        return Err(format!(
            "error disagreement: ours {our_err:?}, svgtypes error: {their_err}"
        ));
    }
    let scale = ours.iter().fold(1.0f64, |m, s| match s {
        AbsSegment::MoveTo(p) | AbsSegment::LineTo(p) => m.max(p[0].abs()).max(p[1].abs()),
        AbsSegment::CubicTo(a, b, p) => m
            .max(a[0].abs())
            .max(a[1].abs())
            .max(b[0].abs())
            .max(b[1].abs())
            .max(p[0].abs())
            .max(p[1].abs()),
        AbsSegment::QuadTo(a, p) => m
            .max(a[0].abs())
            .max(a[1].abs())
            .max(p[0].abs())
            .max(p[1].abs()),
        AbsSegment::ArcTo { to, .. } => m.max(to[0].abs()).max(to[1].abs()),
        AbsSegment::ClosePath => m,
    });
    let mut j = 0;
    let mut at = [0.0, 0.0];
    let mut start = [0.0, 0.0];
    // Where both report an error they may stop one segment apart (svgtypes rejects a
    // number like "1E" whole, batten reads "1" and rejects the "E"): then the shorter
    // list must be a prefix of the longer one.
    let both_err = our_err.is_some() && their_err;
    for (i, s) in ours.iter().enumerate() {
        let t = theirs.get(j).copied();
        if t.is_none() && both_err {
            return Ok(());
        }
        let bad = || format!("segment {i}: ours {s:?}, svgtypes {t:?}");
        match (*s, t) {
            (AbsSegment::MoveTo(p), Some(SimplePathSegment::MoveTo { x, y }))
                if close(p, x, y, scale) =>
            {
                at = p;
                start = p;
            }
            (AbsSegment::LineTo(p), Some(SimplePathSegment::LineTo { x, y }))
                if close(p, x, y, scale) =>
            {
                at = p
            }
            (
                AbsSegment::CubicTo(a, b, p),
                Some(SimplePathSegment::CurveTo {
                    x1,
                    y1,
                    x2,
                    y2,
                    x,
                    y,
                }),
            ) if close(a, x1, y1, scale) && close(b, x2, y2, scale) && close(p, x, y, scale) => {
                at = p
            }
            (AbsSegment::QuadTo(a, p), Some(SimplePathSegment::Quadratic { x1, y1, x, y }))
                if close(a, x1, y1, scale) && close(p, x, y, scale) =>
            {
                at = p
            }
            (AbsSegment::ClosePath, Some(SimplePathSegment::ClosePath)) => at = start,
            (
                AbsSegment::ArcTo {
                    rx,
                    ry,
                    rotation,
                    large_arc,
                    sweep,
                    to,
                },
                _,
            ) => {
                match Arc::from_svg_endpoint(at, [rx, ry], rotation, large_arc, sweep, to) {
                    // Equal end points: the arc is omitted (SVG 1.1, F.6.2), by both.
                    None if at == to => match t {
                        Some(SimplePathSegment::LineTo { x, y }) if close(to, x, y, scale) => {}
                        // A departure of svgtypes (through kurbo): with the large-arc flag it
                        // draws a whole ellipse back to the same point. See the named test.
                        // Only when its cubics lead back to the point within a few (a whole
                        // ellipse); otherwise svgtypes omitted the arc too and the cubic
                        // belongs to the next command.
                        Some(SimplePathSegment::CurveTo { .. }) => {
                            let back = (j..theirs.len().min(j + 8)).find(|&m| {
                                matches!(theirs[m], SimplePathSegment::CurveTo { x, y, .. } if close(to, x, y, scale))
                            });
                            match back {
                                Some(m)
                                    if (j..=m).all(|q| {
                                        matches!(theirs[q], SimplePathSegment::CurveTo { .. })
                                    }) =>
                                {
                                    j = m
                                }
                                _ => continue,
                            }
                        }
                        _ => continue,
                    },
                    None => match t {
                        Some(SimplePathSegment::LineTo { x, y }) if close(to, x, y, scale) => {}
                        _ => return Err(bad()),
                    },
                    Some(arc) => {
                        let seg = Segment::Arc(arc);
                        let size = scale.max(arc.u.length()).max(arc.v.length());
                        loop {
                            let Some(SimplePathSegment::CurveTo {
                                x1,
                                y1,
                                x2,
                                y2,
                                x,
                                y,
                            }) = theirs.get(j).copied()
                            else {
                                return Err(bad());
                            };
                            // The cubic's middle lies on our arc within kurbo's tolerance.
                            let mid = DVec3::new(
                                0.125 * at[0] + 0.375 * x1 + 0.375 * x2 + 0.125 * x,
                                0.125 * at[1] + 0.375 * y1 + 0.375 * y2 + 0.125 * y,
                                0.0,
                            );
                            let (_, dist) = nearest(&seg, mid);
                            // kurbo's 0.1 is an estimate; on huge, eccentric arcs (radii
                            // scaled up to reach far end points) its error grows to about
                            // 1e-7 of the arc's size.
                            if dist > 0.1 + 1e-7 * size {
                                return Err(format!("{}: arc cubic off by {dist}", bad()));
                            }
                            at = [x, y];
                            if close(to, x, y, size) {
                                // kurbo may end with a sliver of a cubic from rounding.
                                while let Some(SimplePathSegment::CurveTo {
                                    x1,
                                    y1,
                                    x2,
                                    y2,
                                    x,
                                    y,
                                }) = theirs.get(j + 1).copied()
                                {
                                    if close(to, x1, y1, size)
                                        && close(to, x2, y2, size)
                                        && close(to, x, y, size)
                                    {
                                        j += 1;
                                    } else {
                                        break;
                                    }
                                }
                                break;
                            }
                            j += 1;
                        }
                    }
                }
                at = to;
            }
            _ => return Err(bad()),
        }
        j += 1;
    }
    if j != theirs.len() && departure.is_none() && !both_err {
        return Err(format!(
            "svgtypes has {} more segments: {:?}",
            theirs.len() - j,
            &theirs[j..]
        ));
    }
    Ok(())
}

/// Where svgtypes accepts what the SVG grammar does not, the name of the rule.
fn known_departure(d: &str, offset: usize) -> Option<&'static str> {
    let before = d[..offset].trim_end_matches([' ', '\t', '\n', '\r', '\x0c']);
    let next = d[offset..].trim_start_matches([' ', '\t', '\n', '\r', '\x0c']);
    // SVG 1.1 path grammar (8.3.9): "drawto-commands: drawto-command | drawto-command wsp*
    // drawto-commands" -- only white space separates commands; a comma may only stand
    // between numbers (comma-wsp inside a coordinate sequence).
    (before.ends_with(',')
        && (next.is_empty() || next.starts_with(|c: char| c.is_ascii_alphabetic())))
    .then_some("comma before a command or at the end")
}

#[test]
fn svgtypes_departure_comma_before_a_command() {
    // svgtypes reads both paths without error; by the grammar the comma is not allowed.
    for d in ["M0 0,M0 0", "M 10 20, L 30 40", "M 10 20,"] {
        assert!(SimplifyingPathParser::from(d).all(|s| s.is_ok()), "{d}");
        let (segs, err) = parse_raw(d);
        assert!(err.is_some(), "{d}");
        assert_eq!(segs.len(), 1, "{d}: kept up to the last good segment");
        assert!(known_departure(d, err.unwrap().offset).is_some());
    }
}

#[test]
fn svgtypes_departure_comma_after_an_arc_flag() {
    // SVG 2 path grammar (9.3.9): elliptical_arc_argument ::= number comma_wsp? number
    // comma_wsp? number comma_wsp flag comma_wsp? flag comma_wsp? coordinate_pair.
    // A comma may follow either flag; svgtypes rejects one after the large-arc flag.
    let d = "M0 0 A1 1 0 0 ,1 5 5";
    assert!(SimplifyingPathParser::from(d).any(|s| s.is_err()));
    let (segs, err) = parse_raw(d);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(segs.len(), 2);
}

#[test]
fn svgtypes_departure_arc_to_its_own_start() {
    // SVG 1.1 implementation notes F.6.2: "If the endpoints (x1, y1) and (x2, y2) are
    // identical, then this is equivalent to omitting the elliptical arc segment entirely."
    // Here the second arc starts where the first ended; svgtypes (through kurbo) draws a
    // whole circle for it, batten omits it. Found by the random comparison below.
    let one = "M0 0 A1 1 60 1 1 0 4";
    let two = "M0 0 A1 1 60 1 1 0 4 1 1 60 1 1 0 4";
    let count = |d: &str| SimplifyingPathParser::from(d).filter(|s| s.is_ok()).count();
    assert!(
        count(two) > count(one),
        "svgtypes adds segments for the second arc"
    );
    let subs = |d: &str| batten::io::svg::subpaths_from(&absolutize(&parse_raw(d).0));
    assert_eq!(subs(two), subs(one), "batten omits it");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn batten_agrees_with_svgtypes(d in path_string()) {
        if let Err(e) = compare(&d) {
            prop_assert!(false, "{d:?}: {e}");
        }
    }
}
