//! The DXF reader: sections, the layer table, blocks and entities, to the model in world
//! coordinates (OCS entities mapped by the arbitrary axis algorithm, blocks expanded).

use super::tags::{self, Tag};
use super::{MAX_DEPTH, MAX_INSERTS, ReadOptions};
use crate::bspline::BSpline;
use crate::io::{Document, Error, Frame, Unit, Warning};
use crate::path::{Arc, CurveKind, CurveSource, Path, Segment, Subpath};
use crate::vector::DVec3;
use glam::{DAffine3, DMat3};
use std::collections::{HashMap, HashSet};
use std::f64::consts::TAU;

/// One entity: its type and its groups (the 0 group first).
#[derive(Clone, Copy)]
struct Entity<'t, 'a> {
    tags: &'t [Tag<'a>],
}

impl<'t, 'a> Entity<'t, 'a> {
    fn kind(&self) -> std::borrow::Cow<'t, str> {
        self.tags[0].text()
    }

    fn pos(&self) -> usize {
        self.tags[0].pos
    }

    fn first(&self, code: i32) -> Option<&'t Tag<'a>> {
        self.tags[1..].iter().find(|t| t.code == code)
    }

    fn real(&self, code: i32) -> Option<f64> {
        self.first(code).and_then(Tag::real)
    }

    fn int(&self, code: i32) -> Option<i64> {
        self.first(code).and_then(Tag::int)
    }

    fn text(&self, code: i32) -> Option<String> {
        self.first(code).map(|t| t.text().into_owned())
    }

    /// The first groups of the codes every entity may have (5 handle, 6 linetype, 8 layer,
    /// 60 visibility, 62 colour, 67 space), found in one pass over the entity.
    fn common(&self) -> Common<'t, 'a> {
        let mut c = Common::default();
        for t in &self.tags[1..] {
            let slot = match t.code {
                5 => &mut c.handle,
                6 => &mut c.linetype,
                8 => &mut c.layer,
                60 => &mut c.visibility,
                62 => &mut c.color,
                67 => &mut c.space,
                _ => continue,
            };
            if slot.is_none() {
                *slot = Some(t);
            }
        }
        c
    }

    /// The point of codes `c`, `c + 10`, `c + 20` (z 0 when absent); `None` when x or y is
    /// missing or not a finite number.
    fn point(&self, c: i32) -> Option<DVec3> {
        Some(DVec3::new(
            self.real(c)?,
            self.real(c + 10)?,
            self.real(c + 20).unwrap_or(0.0),
        ))
    }

    /// The extrusion direction (210), normalized; +Z when absent.
    fn extrusion(&self) -> Option<DVec3> {
        match self.point(210) {
            None if self.first(210).is_none() => Some(DVec3::Z),
            None => None,
            Some(n) => n.try_normalize(),
        }
    }
}

/// An entity's common groups ([`Entity::common`]).
#[derive(Default)]
struct Common<'t, 'a> {
    handle: Option<&'t Tag<'a>>,
    linetype: Option<&'t Tag<'a>>,
    layer: Option<&'t Tag<'a>>,
    visibility: Option<&'t Tag<'a>>,
    color: Option<&'t Tag<'a>>,
    space: Option<&'t Tag<'a>>,
}

/// The OCS of an extrusion direction, as the map from object to world coordinates (the
/// arbitrary axis algorithm of the DXF reference: Ax = Wy x N when N is within 1/64 of
/// the Z axis, else Wz x N; Ay = N x Ax).
pub(crate) fn ocs(n: DVec3) -> DAffine3 {
    if n == DVec3::Z {
        return DAffine3::IDENTITY;
    }
    let ax = if n.x.abs() < 1.0 / 64.0 && n.y.abs() < 1.0 / 64.0 {
        DVec3::Y.cross(n)
    } else {
        DVec3::Z.cross(n)
    }
    .normalize();
    let ay = n.cross(ax).normalize();
    DAffine3::from_mat3(DMat3::from_cols(ax, ay, n))
}

/// A block definition: its base point and its entities.
struct Block<'t, 'a> {
    base: DVec3,
    entities: Vec<Entity<'t, 'a>>,
}

/// A layer's state from the LAYER table.
#[derive(Default, Clone)]
struct Layer {
    color: Option<i64>,
    off: bool,
    frozen: bool,
}

struct Reader<'t, 'a, 'o> {
    opts: &'o ReadOptions,
    binary: bool,
    doc: Document,
    blocks: HashMap<String, Block<'t, 'a>>,
    layers: HashMap<String, Layer>,
    /// Block references expanded so far (bounded by [`MAX_INSERTS`]).
    inserts: usize,
    /// Control points read so far (bounded by `io::MAX_CONTROL_POINTS`).
    points: usize,
    /// Paper-space entities passed over.
    paper: usize,
}

/// Reads a DXF file (ASCII or binary).
pub fn read(bytes: &[u8], opts: &ReadOptions) -> Result<Document, Error> {
    let binary = tags::binary_sentinel(bytes).is_some();
    let all = if binary {
        tags::binary(bytes)?
    } else {
        tags::ascii(bytes)?
    };
    let mut r = Reader {
        opts,
        binary,
        doc: Document::default(),
        blocks: HashMap::new(),
        layers: HashMap::new(),
        inserts: 0,
        points: 0,
        paper: 0,
    };
    r.doc.frame = Frame::model(Unit::Unitless, None);
    let mut entities = Vec::new();
    let mut comment_unit = None;
    let mut i = 0;
    while i < all.len() {
        let t = &all[i];
        if t.code == 0 && t.is("EOF") {
            break;
        }
        if t.code == 999 {
            // A comment; batten's writer keeps a unit DXF has no code for in one.
            if let Some(u) = t
                .text()
                .strip_prefix(super::write::FRAME_COMMENT)
                .and_then(|s| Unit::from_symbol(s.trim()))
            {
                comment_unit = Some(u);
            }
            i += 1;
            continue;
        }
        if t.code == 9 && all.get(i + 1).is_some_and(|v| v.code != 0) {
            // A header variable after the HEADER's ENDSEC, as some writers leave them.
            r.problem(
                t.pos,
                format!(
                    "header variable {} outside the HEADER section: read",
                    t.text()
                ),
            )?;
            let end = (i + 1..all.len())
                .find(|&k| all[k].code == 0 || all[k].code == 9)
                .unwrap_or(all.len());
            r.header(&all[i..end])?;
            i = end;
            continue;
        }
        if !(t.code == 0 && t.is("SECTION")) {
            r.problem(
                t.pos,
                format!("group {} {:?} outside a section: skipped", t.code, t.text()),
            )?;
            i += 1;
            continue;
        }
        let name = all
            .get(i + 1)
            .filter(|t| t.code == 2)
            .map(|t| t.text().into_owned());
        let start = i + if name.is_some() { 2 } else { 1 };
        let end = (start..all.len())
            .find(|&k| {
                all[k].code == 0
                    && (all[k].is("ENDSEC") || all[k].is("SECTION") || all[k].is("EOF"))
            })
            .unwrap_or(all.len());
        if end == all.len() || !all[end].is("ENDSEC") {
            r.problem(
                t.pos,
                format!("section {name:?} has no ENDSEC: read to where the next begins"),
            )?;
        }
        let body = &all[start..end];
        match name.as_deref() {
            Some("HEADER") => r.header(body)?,
            Some("TABLES") => r.tables(body),
            Some("BLOCKS") => r.blocks_section(body)?,
            Some("ENTITIES") => entities.extend(split(body)),
            _ => {}
        }
        i = if end < all.len() && all[end].is("ENDSEC") {
            end + 1
        } else {
            end
        };
    }
    if let (Some(u), Unit::Unitless) = (comment_unit, r.doc.frame.unit) {
        r.doc.frame.unit = u;
    }
    let mut visiting = HashSet::new();
    let ents = entities;
    r.entities(&ents, DAffine3::IDENTITY, 0, &mut visiting, None)?;
    if r.paper > 0 {
        r.doc.warnings.push(Warning {
            line: None,
            message: format!(
                "{} paper-space entities (group 67 = 1) not read: the model space is the drawing (ReadOptions::paper_space reads them too)",
                r.paper
            ),
        });
    }
    Ok(r.doc)
}

/// The entities of a run of groups: each starts at a 0 group.
fn split<'t, 'a>(tags: &'t [Tag<'a>]) -> Vec<Entity<'t, 'a>> {
    let mut out = Vec::new();
    let mut start = None;
    for (k, t) in tags.iter().enumerate() {
        if t.code == 0 {
            if let Some(s) = start {
                out.push(Entity { tags: &tags[s..k] });
            }
            start = Some(k);
        }
    }
    if let Some(s) = start {
        out.push(Entity { tags: &tags[s..] });
    }
    out
}

/// `$INSUNITS` to a unit (DXF reference, HEADER variables).
pub(super) fn unit_of(code: i64) -> Option<Unit> {
    Some(match code {
        0 => Unit::Unitless,
        1 => Unit::In,
        2 => Unit::Ft,
        3 => Unit::Mi,
        4 => Unit::Mm,
        5 => Unit::Cm,
        6 => Unit::M,
        7 => Unit::Km,
        8 => Unit::Microinch,
        9 => Unit::Mil,
        10 => Unit::Yd,
        11 => Unit::Angstrom,
        12 => Unit::Nm,
        13 => Unit::Um,
        14 => Unit::Dm,
        15 => Unit::Dam,
        16 => Unit::Hm,
        17 => Unit::Gm,
        18 => Unit::Au,
        19 => Unit::Ly,
        _ => return None,
    })
}

impl<'t, 'a> Reader<'t, 'a, '_> {
    /// A problem: an error when strict, else a warning and the reader goes on.
    fn problem(&mut self, pos: usize, message: String) -> Result<(), Error> {
        let (line, column, message) = if self.binary {
            (1, pos + 1, format!("byte {pos}: {message}"))
        } else {
            (pos, 1, message)
        };
        if self.opts.strict {
            return Err(Error::Syntax {
                line,
                column,
                message,
            });
        }
        self.doc.warnings.push(Warning {
            line: (!self.binary).then_some(line),
            message,
        });
        Ok(())
    }

    fn header(&mut self, body: &[Tag]) -> Result<(), Error> {
        let mut k = 0;
        while k < body.len() {
            if body[k].code == 9 && body[k].is("$INSUNITS") {
                match body.get(k + 1).and_then(Tag::int) {
                    Some(c) => match unit_of(c) {
                        Some(u) => self.doc.frame.unit = u,
                        None => self.problem(
                            body[k].pos,
                            format!("$INSUNITS {c} is not a unit batten knows: read as unitless"),
                        )?,
                    },
                    None => self.problem(body[k].pos, "$INSUNITS has no integer value".into())?,
                }
            }
            k += 1;
        }
        Ok(())
    }

    fn tables(&mut self, body: &'t [Tag<'a>]) {
        for e in split(body) {
            if e.kind() == "LAYER"
                && let Some(name) = e.text(2)
            {
                let color = e.int(62);
                let flags = e.int(70).unwrap_or(0);
                self.layers.insert(
                    name,
                    Layer {
                        color,
                        off: color.is_some_and(|c| c < 0),
                        frozen: flags & 1 != 0,
                    },
                );
            }
        }
    }

    fn blocks_section(&mut self, body: &'t [Tag<'a>]) -> Result<(), Error> {
        let ents = split(body);
        let mut k = 0;
        while k < ents.len() {
            let e = ents[k];
            if e.kind() != "BLOCK" {
                k += 1;
                continue;
            }
            let end = (k + 1..ents.len())
                .find(|&j| ents[j].kind() == "ENDBLK")
                .unwrap_or(ents.len());
            if end == ents.len() {
                self.problem(
                    e.pos(),
                    "BLOCK without ENDBLK: read to the end of the section".into(),
                )?;
            }
            let name = e.text(2).unwrap_or_default();
            let base = e.point(10).unwrap_or(DVec3::ZERO);
            self.blocks.insert(
                name,
                Block {
                    base,
                    entities: ents[k + 1..end].to_vec(),
                },
            );
            k = end + 1;
        }
        Ok(())
    }

    /// Draws a run of entities with the map `m` (block references applied), `depth` inserts
    /// deep. `inherited` is the layer of the INSERT, for entities on layer 0 inside blocks.
    fn entities(
        &mut self,
        ents: &[Entity<'t, 'a>],
        m: DAffine3,
        depth: usize,
        visiting: &mut HashSet<String>,
        inherited: Option<&str>,
    ) -> Result<(), Error> {
        let mut k = 0;
        while k < ents.len() {
            let e = ents[k];
            let kind = e.kind();
            if depth == 0
                && !self.opts.paper_space
                && e.common().space.and_then(Tag::int) == Some(1)
            {
                self.paper += 1;
                k += 1;
                continue;
            }
            if kind == "POLYLINE" {
                let end = (k + 1..ents.len())
                    .find(|&j| ents[j].kind() != "VERTEX")
                    .unwrap_or(ents.len());
                self.polyline(e, &ents[k + 1..end], m, inherited)?;
                k = if end < ents.len() && ents[end].kind() == "SEQEND" {
                    end + 1
                } else {
                    end
                };
                continue;
            }
            match kind.as_ref() {
                "INSERT" => self.insert(e, m, depth, visiting, inherited)?,
                _ => {
                    if let Some(segments) = self.curve(e)? {
                        self.push(e, segments, m, inherited)?;
                    }
                }
            }
            k += 1;
        }
        Ok(())
    }

    /// A curve entity's subpaths in its block's coordinates; `None` for entities that are
    /// not curves (or broken ones, reported).
    fn curve(&mut self, e: Entity) -> Result<Option<Vec<Subpath>>, Error> {
        let kind = e.kind();
        let broken = |what: &str| format!("{kind} {what}: skipped");
        let out = match kind.as_ref() {
            "LINE" => match (e.point(10), e.point(11)) {
                // A LINE of no length is kept: it is in the drawing (a point mark, say).
                (Some(a), Some(b)) => vec![Subpath::new(vec![Segment::Line([a, b])], false)],
                _ => return self.skip(e, broken("without both end points")),
            },
            "CIRCLE" | "ARC" => {
                let (Some(c), Some(r), Some(n)) = (e.point(10), e.real(40), e.extrusion()) else {
                    return self.skip(e, broken("without a centre, a radius and an extrusion"));
                };
                if !(r > 0.0) {
                    return self.skip(e, broken(&format!("of radius {r}")));
                }
                let (start, sweep) = if kind == "ARC" {
                    let (Some(a), Some(b)) = (e.real(50), e.real(51)) else {
                        return self.skip(e, broken("without start and end angles"));
                    };
                    let sweep = (b - a).rem_euclid(360.0);
                    // Angles as given may be any number of turns: one is enough.
                    (
                        a.rem_euclid(360.0).to_radians(),
                        if sweep == 0.0 {
                            TAU
                        } else {
                            sweep.to_radians()
                        },
                    )
                } else {
                    (0.0, TAU)
                };
                let o = ocs(n);
                let arc = Arc {
                    center: o.transform_point3(c),
                    u: o.transform_vector3(DVec3::new(r, 0.0, 0.0)),
                    v: o.transform_vector3(DVec3::new(0.0, r, 0.0)),
                    start,
                    sweep,
                };
                vec![Subpath::new(vec![Segment::Arc(arc)], kind == "CIRCLE")]
            }
            "ELLIPSE" => {
                let (Some(c), Some(major), Some(ratio), Some(n)) =
                    (e.point(10), e.point(11), e.real(40), e.extrusion())
                else {
                    return self.skip(e, broken("without centre, major axis, ratio and extrusion"));
                };
                // The reference says ratio <= 1; writers exceed it, and the curve is still
                // well defined (the minor axis is then the longer one).
                if !(ratio > 0.0) || major.length() == 0.0 {
                    return self.skip(
                        e,
                        broken(&format!("with ratio {ratio} or a zero major axis")),
                    );
                }
                let (a, b) = (e.real(41).unwrap_or(0.0), e.real(42).unwrap_or(TAU));
                let sweep = (b - a).rem_euclid(TAU);
                let a = a.rem_euclid(TAU);
                let sweep = if sweep < 1e-12 { TAU } else { sweep };
                let minor = n.cross(major) * ratio;
                let arc = Arc {
                    center: c,
                    u: major,
                    v: minor,
                    start: a,
                    sweep,
                };
                let closed = sweep == TAU;
                vec![Subpath::new(vec![Segment::Arc(arc)], closed)]
            }
            "LWPOLYLINE" => {
                let n = e.extrusion().unwrap_or(DVec3::Z);
                let z = e.real(38).unwrap_or(0.0);
                let mut verts: Vec<(DVec3, f64)> = Vec::new();
                let mut k = 1;
                let t = e.tags;
                while k < t.len() {
                    if t[k].code == 10 {
                        let (Some(x), Some(y)) = (
                            t[k].real(),
                            t.get(k + 1).filter(|t| t.code == 20).and_then(Tag::real),
                        ) else {
                            return self.skip(e, broken("with a vertex that is not two numbers"));
                        };
                        verts.push((DVec3::new(x, y, z), 0.0));
                        k += 2;
                        continue;
                    }
                    if t[k].code == 42
                        && let (Some(v), Some(b)) = (verts.last_mut(), t[k].real())
                    {
                        v.1 = b;
                    }
                    k += 1;
                }
                if let Some(said) = e.int(90).filter(|c| *c != verts.len() as i64) {
                    self.problem(
                        e.pos(),
                        format!(
                            "LWPOLYLINE says {said} vertices (90) and has {}: the vertices read",
                            verts.len()
                        ),
                    )?;
                }
                let closed = e.int(70).unwrap_or(0) & 1 != 0;
                match bulge_path(&verts, closed, ocs(n)) {
                    Some(s) => vec![s],
                    None => return Ok(None),
                }
            }
            "HATCH" => match self.hatch(e)? {
                Some(s) => s,
                None => return Ok(None),
            },
            "SPLINE" => match self.spline(e)? {
                Some(s) => vec![s],
                None => return Ok(None),
            },
            _ => return Ok(None),
        };
        Ok(Some(out))
    }

    /// A HATCH's boundary paths, each a closed subpath in world coordinates: polyline
    /// paths (with bulges) and edge paths of lines, circular arcs, elliptic arcs and
    /// splines. Clockwise arc and ellipse edges store the complements of their angles
    /// (360 - angle), as the DXF reference and ezdxf have it.
    fn hatch(&mut self, e: Entity) -> Result<Option<Vec<Subpath>>, Error> {
        let t = e.tags;
        let n = e.extrusion().unwrap_or(DVec3::Z);
        let z = e.point(10).map_or(0.0, |p| p.z);
        let o = ocs(n);
        let Some(start) = t.iter().position(|g| g.code == 91) else {
            return Ok(None);
        };
        let paths = t[start].int().unwrap_or(0).max(0) as usize;
        let mut k = start + 1;
        let mut out = Vec::new();
        // The groups from k on, read in order.
        let at = |k: usize, code: i32| t.get(k).filter(|g| g.code == code);
        let real = |k: usize, code: i32| at(k, code).and_then(Tag::real);
        let pt = |k: usize, c: i32| -> Option<DVec3> {
            Some(DVec3::new(real(k, c)?, real(k + 1, c + 10)?, z))
        };
        let bad = |k: usize| t.get(k).map_or(e.pos(), |g| g.pos);
        for _ in 0..paths.min(t.len()) {
            let Some(flags) = at(k, 92).and_then(Tag::int) else {
                self.problem(
                    bad(k),
                    "HATCH boundary path without its type (92): the rest of the hatch skipped"
                        .into(),
                )?;
                break;
            };
            k += 1;
            let mut segs = Vec::new();
            if flags & 2 != 0 {
                let has_bulge = at(k, 72).and_then(Tag::int).unwrap_or(0) != 0;
                k += usize::from(at(k, 72).is_some());
                k += usize::from(at(k, 73).is_some());
                let count = at(k, 93).and_then(Tag::int).unwrap_or(0).max(0) as usize;
                k += usize::from(at(k, 93).is_some());
                let mut verts = Vec::new();
                for _ in 0..count.min(t.len()) {
                    let Some(p) = pt(k, 10) else {
                        self.problem(
                            bad(k),
                            format!(
                                "HATCH polyline path says {count} vertices and has {}: those read",
                                verts.len()
                            ),
                        )?;
                        break;
                    };
                    k += 2;
                    let mut b = 0.0;
                    if has_bulge && at(k, 42).is_some() {
                        b = real(k, 42).unwrap_or(0.0);
                        k += 1;
                    }
                    verts.push((p, b));
                }
                if let Some(s) = bulge_path(&verts, true, o) {
                    segs = s.segments;
                }
            } else {
                let edges = at(k, 93).and_then(Tag::int).unwrap_or(0).max(0) as usize;
                k += usize::from(at(k, 93).is_some());
                for _ in 0..edges.min(t.len()) {
                    let Some(kind) = at(k, 72).and_then(Tag::int) else {
                        break;
                    };
                    k += 1;
                    let seg = match kind {
                        1 => {
                            let (Some(a), Some(b)) = (pt(k, 10), pt(k + 2, 11)) else {
                                break;
                            };
                            k += 4;
                            Some(Segment::Line([a, b]))
                        }
                        2 | 3 => {
                            let Some(c) = pt(k, 10) else { break };
                            k += 2;
                            let (u, v) = if kind == 2 {
                                let Some(r) = real(k, 40) else { break };
                                k += 1;
                                (DVec3::new(r, 0.0, 0.0), DVec3::new(0.0, r, 0.0))
                            } else {
                                let (Some(mx), Some(my), Some(ratio)) =
                                    (real(k, 11), real(k + 1, 21), real(k + 2, 40))
                                else {
                                    break;
                                };
                                k += 3;
                                let m = DVec3::new(mx, my, 0.0);
                                (m, DVec3::Z.cross(m) * ratio)
                            };
                            let (Some(a), Some(b)) = (real(k, 50), real(k + 1, 51)) else {
                                break;
                            };
                            k += 2;
                            let ccw = at(k, 73).and_then(Tag::int).unwrap_or(1) != 0;
                            k += usize::from(at(k, 73).is_some());
                            let span = (b - a).rem_euclid(360.0);
                            let span = if span == 0.0 && a != b { 360.0 } else { span };
                            let full = (b - a).abs() >= 360.0;
                            let span = if full { 360.0 } else { span };
                            // Clockwise: the angles are stored as 360 - angle.
                            let (start, sweep) = if ccw { (a, span) } else { (-a, -span) };
                            let start = start.rem_euclid(360.0);
                            (u.length() > 0.0 && span > 0.0).then(|| {
                                Segment::Arc(Arc {
                                    center: c,
                                    u,
                                    v,
                                    start: start.to_radians(),
                                    sweep: sweep.to_radians(),
                                })
                            })
                        }
                        4 => {
                            let degree = at(k, 94).and_then(Tag::int).unwrap_or(3);
                            k += 1;
                            let rational = at(k, 73).and_then(Tag::int).unwrap_or(0) != 0;
                            k += usize::from(at(k, 73).is_some());
                            k += usize::from(at(k, 74).is_some());
                            let nk = at(k, 95).and_then(Tag::int).unwrap_or(0).max(0) as usize;
                            k += 1;
                            let nc = at(k, 96).and_then(Tag::int).unwrap_or(0).max(0) as usize;
                            k += 1;
                            let mut knots = Vec::new();
                            while let Some(x) = at(k, 40) {
                                knots.push(x.real());
                                k += 1;
                            }
                            let mut points = Vec::new();
                            let mut weights = Vec::new();
                            while at(k, 10).is_some() {
                                points.push(pt(k, 10));
                                k += 2;
                                if rational && at(k, 42).is_some() {
                                    weights.push(real(k, 42));
                                    k += 1;
                                }
                            }
                            // Fit points and end tangents, when present, are passed over:
                            // the control points are the curve.
                            if let Some(nf) = at(k, 97).and_then(Tag::int) {
                                k += 1 + 2 * nf.max(0) as usize;
                                for c in [12, 13] {
                                    if at(k, c).is_some() {
                                        k += 2;
                                    }
                                }
                            }
                            let (Some(knots), Some(points), Some(weights)) = (
                                knots.into_iter().collect::<Option<Vec<f64>>>(),
                                points.into_iter().collect::<Option<Vec<DVec3>>>(),
                                weights.into_iter().collect::<Option<Vec<f64>>>(),
                            ) else {
                                break;
                            };
                            if knots.len() != nk || points.len() != nc {
                                self.problem(
                                    bad(k),
                                    format!(
                                        "HATCH spline edge says {nk} knots and {nc} control points and has {} and {}: those read",
                                        knots.len(),
                                        points.len()
                                    ),
                                )?;
                            }
                            let w = (rational
                                && weights.len() == points.len()
                                && weights.iter().any(|w| *w != 1.0))
                            .then_some(weights);
                            match BSpline::new(
                                usize::try_from(degree).unwrap_or(0),
                                knots,
                                points,
                                w,
                            ) {
                                Ok(b) => Some(Segment::BSpline(b)),
                                Err(err) => {
                                    self.problem(
                                        bad(k),
                                        format!("HATCH spline edge: {err}: skipped"),
                                    )?;
                                    None
                                }
                            }
                        }
                        _ => {
                            self.problem(bad(k), format!("HATCH edge of unknown type {kind}: the rest of the hatch skipped"))?;
                            return Ok((!out.is_empty()).then_some(out));
                        }
                    };
                    if let Some(sg) = seg {
                        segs.push(sg.transformed(&o));
                    }
                }
            }
            // The source boundary objects.
            if let Some(ns) = at(k, 97).and_then(Tag::int) {
                k += 1;
                for _ in 0..ns.max(0) {
                    if at(k, 330).is_some() {
                        k += 1;
                    }
                }
            }
            if !segs.is_empty() {
                out.push(Subpath::new(segs, true));
            }
        }
        Ok((!out.is_empty()).then_some(out))
    }

    fn skip(&mut self, e: Entity, message: String) -> Result<Option<Vec<Subpath>>, Error> {
        self.problem(e.pos(), message)?;
        Ok(None)
    }

    /// A SPLINE from its control points, knots and weights, as it is.
    fn spline(&mut self, e: Entity) -> Result<Option<Subpath>, Error> {
        let degree = e.int(71).unwrap_or(3);
        let mut knots = Vec::new();
        let mut weights = Vec::new();
        let mut points = Vec::new();
        let mut fit = Vec::new();
        let t = e.tags;
        let mut k = 1;
        let point_at = |k: usize, c: i32| {
            let y = t
                .get(k + 1)
                .filter(|t| t.code == c + 10)
                .and_then(Tag::real);
            let z = t
                .get(k + 2)
                .filter(|t| t.code == c + 20)
                .and_then(Tag::real);
            t[k].real()
                .zip(y)
                .map(|(x, y)| DVec3::new(x, y, z.unwrap_or(0.0)))
        };
        while k < t.len() {
            match t[k].code {
                40 => knots.push(t[k].real()),
                41 => weights.push(t[k].real()),
                10 => points.push(point_at(k, 10)),
                11 => fit.push(point_at(k, 11)),
                _ => {}
            }
            k += 1;
        }
        for (code, what, n) in [
            (72, "knots", knots.len()),
            (73, "control points", points.len()),
            (74, "fit points", fit.len()),
        ] {
            if let Some(said) = e.int(code).filter(|c| *c != n as i64) {
                self.problem(
                    e.pos(),
                    format!("SPLINE says {said} {what} ({code}) and has {n}: those read"),
                )?;
            }
        }
        if points.is_empty() {
            return self.fit_spline(e, fit);
        }
        let (Some(knots), Some(points), Some(weights)) = (
            knots.into_iter().collect::<Option<Vec<f64>>>(),
            points.into_iter().collect::<Option<Vec<DVec3>>>(),
            weights.into_iter().collect::<Option<Vec<f64>>>(),
        ) else {
            self.problem(
                e.pos(),
                "SPLINE with a knot, weight or control point that is not a finite number: skipped"
                    .into(),
            )?;
            return Ok(None);
        };
        let weights = (!weights.is_empty() && weights.iter().any(|w| *w != 1.0)).then_some(weights);
        if weights.as_ref().is_some_and(|w| w.len() != points.len()) {
            self.problem(
                e.pos(),
                format!(
                    "SPLINE with {} weights for {} control points: skipped",
                    weights.map_or(0, |w| w.len()),
                    points.len()
                ),
            )?;
            return Ok(None);
        }
        let degree = usize::try_from(degree).unwrap_or(0);
        match BSpline::new(degree, knots, points, weights) {
            Ok(b) => {
                let closed = b.is_closed(1e-9 * b.hull_size());
                Ok(Some(Subpath::new(vec![Segment::BSpline(b)], closed)))
            }
            Err(err) => {
                self.problem(e.pos(), format!("SPLINE: {err}: skipped"))?;
                Ok(None)
            }
        }
    }

    /// A SPLINE given by fit points only, interpolated as CAD programs do (ezdxf's notes
    /// on AutoCAD and BricsCAD): a cubic through every fit point with chord-length knots,
    /// the end tangents (12, 13) as unit-speed derivatives when both are given, else zero
    /// second derivatives at the ends; periodic (C2 across the closure) when the spline is
    /// closed (70 bit 1). Repeated fit points are passed over.
    fn fit_spline(&mut self, e: Entity, fit: Vec<Option<DVec3>>) -> Result<Option<Subpath>, Error> {
        let Some(mut fit) = fit.into_iter().collect::<Option<Vec<DVec3>>>() else {
            return self.skip_spline(e, "a fit point that is not finite numbers");
        };
        fit.dedup();
        let closed = e.int(70).unwrap_or(0) & 1 != 0 && fit.len() >= 3;
        if closed && fit.first() == fit.last() {
            fit.pop();
        }
        if fit.len() < 2 {
            return self.skip_spline(e, "neither control points nor two distinct fit points");
        }
        self.points += fit.len();
        let tangent = |c: i32| e.point(c).and_then(|v| v.try_normalize());
        let param = crate::spline::Parameterization::ChordLength;
        let spline = match (closed, tangent(12), tangent(13)) {
            (false, Some(a), Some(b)) => crate::spline::clamped_cubic(&fit, param, a, b),
            _ => crate::spline::natural_cubic(&fit, param, closed),
        };
        let built = spline.map_err(|err| err.to_string()).and_then(|s| {
            let pieces: Vec<crate::bezier::Bezier<DVec3>> = s
                .segments()
                .filter_map(|c| crate::bezier::Bezier::new(c.points.to_vec()).ok())
                .collect();
            let b = BSpline::from_bezier(&pieces, s.knots()).map_err(|err| err.to_string())?;
            // C2 joints: the interior knots go down to multiplicity 1.
            Ok(b.remove_knots(1e-12 * b.hull_size()))
        });
        match built {
            Ok(b) => Ok(Some(Subpath::new(vec![Segment::BSpline(b)], closed))),
            Err(err) => self.skip_spline(e, &err),
        }
    }

    fn skip_spline(&mut self, e: Entity, why: &str) -> Result<Option<Subpath>, Error> {
        self.problem(e.pos(), format!("SPLINE with {why}: skipped"))?;
        Ok(None)
    }

    /// POLYLINE with its VERTEX entities: 2D (OCS, bulges) and 3D polylines; curve- and
    /// spline-fit ones are drawn through their fitted vertices; meshes are passed over.
    fn polyline(
        &mut self,
        e: Entity,
        vertices: &[Entity],
        m: DAffine3,
        inherited: Option<&str>,
    ) -> Result<(), Error> {
        let flags = e.int(70).unwrap_or(0);
        if flags & (16 | 64) != 0 {
            return self.problem(
                e.pos(),
                "POLYLINE mesh (polyface or polygon mesh): passed over".into(),
            );
        }
        let is3d = flags & 8 != 0;
        let n = e.extrusion().unwrap_or(DVec3::Z);
        let z = e.point(10).map_or(0.0, |p| p.z);
        let mut verts = Vec::new();
        for v in vertices {
            let vf = v.int(70).unwrap_or(0);
            // 16: a spline frame control point, not on the curve.
            if vf & 16 != 0 {
                continue;
            }
            let Some(mut p) = v.point(10) else {
                self.problem(v.pos(), "VERTEX without a point: skipped".into())?;
                continue;
            };
            if !is3d {
                p.z = z;
            }
            verts.push((p, if is3d { 0.0 } else { v.real(42).unwrap_or(0.0) }));
        }
        let closed = flags & 1 != 0;
        let o = if is3d { DAffine3::IDENTITY } else { ocs(n) };
        if let Some(s) = bulge_path(&verts, closed, o) {
            self.push(e, vec![s], m, inherited)?;
        }
        Ok(())
    }

    fn insert(
        &mut self,
        e: Entity<'t, 'a>,
        m: DAffine3,
        depth: usize,
        visiting: &mut HashSet<String>,
        inherited: Option<&str>,
    ) -> Result<(), Error> {
        let Some(name) = e.text(2) else {
            return self.problem(e.pos(), "INSERT without a block name: skipped".into());
        };
        if depth >= MAX_DEPTH {
            return self.problem(
                e.pos(),
                format!("INSERT of '{name}' nested deeper than {MAX_DEPTH}: skipped"),
            );
        }
        if visiting.contains(&name) {
            return self.problem(
                e.pos(),
                format!("INSERT of '{name}' inside itself (a block reference cycle): skipped"),
            );
        }
        let Some(block) = self.blocks.get(&name) else {
            return self.problem(
                e.pos(),
                format!("INSERT of unknown block '{name}': skipped"),
            );
        };
        let (base, ents) = (block.base, block.entities.clone());
        let at = e.point(10).unwrap_or(DVec3::ZERO);
        let s = DVec3::new(
            e.real(41).unwrap_or(1.0),
            e.real(42).unwrap_or(1.0),
            e.real(43).unwrap_or(1.0),
        );
        // A z scale of 0 is common in 2D drawings (it flattens, harmlessly); x or y 0
        // collapses the block.
        if s.x * s.y == 0.0 {
            return self.problem(
                e.pos(),
                format!(
                    "INSERT of '{name}' scaled by zero ({}, {}): skipped",
                    s.x, s.y
                ),
            );
        }
        let rot = e.real(50).unwrap_or(0.0).to_radians();
        let n = e.extrusion().unwrap_or(DVec3::Z);
        let (cols, rows) = (e.int(70).unwrap_or(1), e.int(71).unwrap_or(1));
        if cols < 1 || rows < 1 {
            self.problem(
                e.pos(),
                format!(
                    "MINSERT of '{name}' with {cols} columns and {rows} rows: one of each read"
                ),
            )?;
        }
        let (cols, rows) = (cols.max(1), rows.max(1));
        let (dx, dy) = (e.real(44).unwrap_or(0.0), e.real(45).unwrap_or(0.0));
        let copies = cols.saturating_mul(rows);
        if copies as u64 > MAX_INSERTS as u64 || self.inserts + copies as usize > MAX_INSERTS {
            return Err(Error::Syntax {
                line: if self.binary { 1 } else { e.pos() },
                column: 1,
                message: format!(
                    "more than {MAX_INSERTS} block references expanded (INSERT of '{name}', {cols} x {rows})"
                ),
            });
        }
        let layer = e.text(8);
        let inherit = match layer.as_deref() {
            Some("0") | None => inherited.map(str::to_string),
            Some(l) => Some(l.to_string()),
        };
        visiting.insert(name.clone());
        for r in 0..rows {
            for c in 0..cols {
                self.inserts += 1;
                let local = ocs(n)
                    * DAffine3::from_translation(at)
                    * DAffine3::from_rotation_z(rot)
                    * DAffine3::from_translation(DVec3::new(c as f64 * dx, r as f64 * dy, 0.0))
                    * DAffine3::from_scale(s)
                    * DAffine3::from_translation(-base);
                self.entities(&ents, m * local, depth + 1, visiting, inherit.as_deref())?;
            }
        }
        visiting.remove(&name);
        Ok(())
    }

    fn push(
        &mut self,
        e: Entity,
        subpaths: Vec<Subpath>,
        m: DAffine3,
        inherited: Option<&str>,
    ) -> Result<(), Error> {
        self.points += subpaths
            .iter()
            .flat_map(|s| &s.segments)
            .map(crate::io::control_point_count)
            .sum::<usize>();
        if self.points > crate::io::MAX_CONTROL_POINTS {
            return Err(Error::Syntax {
                line: if self.binary { 1 } else { e.pos() },
                column: 1,
                message: format!(
                    "more than {} control points in the document (through block references?)",
                    crate::io::MAX_CONTROL_POINTS
                ),
            });
        }
        let subpaths = if m == DAffine3::IDENTITY {
            subpaths
        } else {
            subpaths.iter().map(|s| s.transformed(&m)).collect()
        };
        let kind = e.kind().into_owned();
        let common = e.common();
        let text = |t: Option<&Tag>| t.map(|t| t.text().into_owned());
        let mut layer = text(common.layer).unwrap_or_else(|| "0".into());
        if layer == "0"
            && let Some(l) = inherited
        {
            layer = l.to_string();
        }
        let mut metadata = vec![
            ("dxf:entity".to_string(), kind.clone()),
            ("layer".into(), layer.clone()),
        ];
        if kind == "HATCH" {
            // A hatch's boundary: marked, with its pattern (SOLID for a fill).
            metadata.push(("dxf:hatch".into(), e.text(2).unwrap_or_default()));
        }
        for (tag, key) in [
            (common.color, "dxf:color"),
            (common.linetype, "dxf:linetype"),
            (common.handle, "dxf:handle"),
        ] {
            if let Some(v) = text(tag) {
                metadata.push((key.into(), v));
            }
        }
        // Group 60: the entity's own visibility (R13 and later).
        let invisible = common.visibility.and_then(Tag::int) == Some(1);
        if invisible {
            metadata.push(("dxf:hidden".into(), "invisible".into()));
        }
        if let Some(l) = self.layers.get(&layer) {
            if (l.frozen || l.off) && !invisible {
                metadata.push((
                    "dxf:hidden".into(),
                    if l.frozen {
                        "layer frozen"
                    } else {
                        "layer off"
                    }
                    .into(),
                ));
            }
            if common.color.is_none()
                && let Some(c) = l.color
            {
                metadata.push(("dxf:layer-color".into(), c.abs().to_string()));
            }
        }
        let source = match kind.as_str() {
            "SPLINE" => CurveSource {
                kind: CurveKind::BSpline,
                degree: e.int(71).unwrap_or(3).max(0) as usize,
                rational: e.int(70).unwrap_or(0) & 4 != 0,
            },
            "LINE" | "LWPOLYLINE" | "POLYLINE"
                if subpaths.iter().all(|s| s.polyline_points().is_some()) =>
            {
                CurveSource {
                    kind: CurveKind::Polyline,
                    degree: 1,
                    rational: false,
                }
            }
            _ => CurveSource {
                kind: CurveKind::Bezier,
                degree: 2,
                rational: true,
            },
        };
        self.doc.paths.push(Path {
            name: None,
            subpaths,
            metadata,
            source: Some(source),
        });
        Ok(())
    }
}

/// A polyline of vertices with bulges (the bulge of vertex i shapes the segment to vertex
/// i + 1: `bulge = tan(sweep / 4)`, positive counter-clockwise), in object coordinates
/// mapped by `o`. `None` when it has no segment.
fn bulge_path(verts: &[(DVec3, f64)], closed: bool, o: DAffine3) -> Option<Subpath> {
    let n = verts.len();
    let count = if closed { n } else { n.saturating_sub(1) };
    let mut segs = Vec::with_capacity(count);
    for i in 0..count {
        let (a, b) = (verts[i], verts[(i + 1) % n]);
        if a.0 == b.0 {
            continue;
        }
        segs.push(bulge_segment(a.0, b.0, a.1).transformed(&o));
    }
    (!segs.is_empty()).then(|| Subpath::new(segs, closed))
}

/// The segment from `a` to `b` with a bulge: a line for 0, else a circular arc of sweep
/// `4 atan(bulge)` in the plane z = a.z.
pub(crate) fn bulge_segment(a: DVec3, b: DVec3, bulge: f64) -> Segment {
    if bulge == 0.0 || !bulge.is_finite() {
        return Segment::Line([a, b]);
    }
    let chord = (b - a).truncate();
    let d = chord.length();
    let sweep = 4.0 * bulge.atan();
    // The centre is off the chord's midpoint by d (1 - b^2) / (4 b), to the left of a -> b
    // for a positive bulge.
    let normal = chord.perp() / d;
    let mid = (a.truncate() + b.truncate()) / 2.0;
    let c = mid + normal * (d * (1.0 - bulge * bulge) / (4.0 * bulge));
    let r = d * (1.0 + bulge * bulge) / (4.0 * bulge.abs());
    let start = (a.truncate() - c).to_angle();
    Segment::Arc(Arc {
        center: c.extend(a.z),
        u: DVec3::new(r, 0.0, 0.0),
        v: DVec3::new(0.0, r, 0.0),
        start,
        sweep,
    })
}
