//! The SVG reader: the XML tree walked as a renderer walks it (viewports, CSS, `<use>`,
//! `<switch>`, what is drawn), every shape and path to the model's segments.

use super::path_data::{AbsSegment, PathError, absolutize, parse_raw};
use super::style::{Declared, Prop};
use super::viewport::{AspectRatio, parse_aspect_ratio, parse_view_box, view_box_transform};
use super::{BATTEN_NS, DRAWN, INKSCAPE_NS, MAX_DEPTH, MAX_NODES, MAX_VISITS, ReadOptions, SVG_NS};
use super::{path_data, style, transform, viewport};
use crate::io::frame::{Frame, SvgRoot, Unit, to_3d};
use crate::io::{Document, Error, Warning};
use crate::path::{Arc, CurveKind, CurveSource, Path, Segment, Subpath};
use crate::vector::DVec3;
use glam::{DAffine2, DMat2, DVec2};
use std::collections::{HashMap, HashSet};
use std::rc::Rc;

/// Reads an SVG document's paths and shapes, with transforms applied, in the root's user
/// space; the document's frame maps them to the model.
pub fn read(text: &str, opts: &ReadOptions) -> Result<Document, Error> {
    let parsing = roxmltree::ParsingOptions {
        // Internal DTD subsets (Illustrator declares entities in one) are read; roxmltree
        // bounds entity expansion (a billion laughs is an error) and resolves no external
        // entity: a reference to one is an error.
        allow_dtd: true,
        nodes_limit: MAX_NODES,
        ..roxmltree::ParsingOptions::default()
    };
    let xml = roxmltree::Document::parse_with_options(text, parsing).map_err(|e| {
        let p = e.pos();
        Error::Syntax {
            line: p.row as usize,
            column: p.col as usize,
            message: format!("XML: {e}"),
        }
    })?;
    let mut ids = HashMap::new();
    for n in xml.descendants().filter(|n| n.is_element()) {
        if let Some(id) = n.attribute("id") {
            ids.entry(id).or_insert(n);
        }
    }
    let mut r = Reader {
        xml: &xml,
        opts,
        doc: Document::default(),
        sheet: style::Sheet::of(&xml),
        ids,
        visiting: HashSet::new(),
        points: 0,
        visits: 0,
    };
    let root = xml.root_element();
    let (frame, viewport) = r.root_frame(root)?;
    r.doc.frame = frame;
    let ctx = Context {
        m: DAffine2::IDENTITY,
        viewport,
        depth: 0,
        hidden: None,
        inherited: Inherited::default(),
        use_size: (None, None),
    };
    r.element(root, &ctx)?;
    Ok(r.doc)
}

/// The frame of an SVG root with no sizing attributes (a 100 x 100 px page): for paths
/// that are in an SVG user space, such as path data read with [`subpaths_from`], so that
/// [`write()`](super::write()) writes them as they are.
pub fn user_space() -> Frame {
    let flip = DAffine2::from_mat2_translation(
        DMat2::from_cols(DVec2::X, DVec2::NEG_Y),
        DVec2::new(0.0, 100.0),
    );
    Frame {
        unit: Unit::Px,
        page: Some(DVec2::splat(100.0)),
        to_model: flip,
        svg: Some(SvgRoot::default()),
    }
}

/// What an element passes on to its children.
#[derive(Clone)]
struct Context {
    /// From the element's user space to the root's.
    m: DAffine2,
    /// The size percentages refer to: the nearest viewport's (its `viewBox` when it has
    /// one), in the element's user units.
    viewport: DVec2,
    depth: usize,
    /// Why the element is not drawn, when it is not (read on with `keep_hidden`).
    hidden: Option<&'static str>,
    inherited: Inherited,
    /// The `width` and `height` of a `<use>` that references an `<svg>`.
    use_size: (Option<f64>, Option<f64>),
}

/// The inherited properties the reader uses (CSS initial values by default).
#[derive(Clone)]
struct Inherited {
    visible: bool,
    fill: Rc<str>,
    stroke: Rc<str>,
    stroke_width: Rc<str>,
    fill_rule: Rc<str>,
    color: Rc<str>,
    font_size: f64,
    /// The label of the Inkscape layer the element is in.
    layer: Option<Rc<str>>,
}

impl Default for Inherited {
    fn default() -> Self {
        Inherited {
            visible: true,
            fill: "black".into(),
            stroke: "none".into(),
            stroke_width: "1".into(),
            fill_rule: "nonzero".into(),
            color: "black".into(),
            font_size: 16.0,
            layer: None,
        }
    }
}

struct Reader<'a, 'i, 'o> {
    xml: &'a roxmltree::Document<'i>,
    opts: &'o ReadOptions,
    doc: Document,
    sheet: style::Sheet<'a>,
    /// Elements by id, the first in document order where ids repeat.
    ids: HashMap<&'a str, roxmltree::Node<'a, 'i>>,
    /// The elements that `<use>` references being drawn now (a cycle closes on one).
    visiting: HashSet<roxmltree::NodeId>,
    /// Control points read so far (bounded by [`crate::io::MAX_CONTROL_POINTS`]).
    points: usize,
    /// Elements visited so far, `<use>` copies included (bounded by [`MAX_VISITS`]).
    visits: usize,
}

/// Which viewport dimension a percentage refers to.
#[derive(Clone, Copy)]
enum Axis {
    X,
    Y,
    Diagonal,
}

/// An absolute length of the root's `width` or `height`: the number and its unit (em and
/// ex taken at the initial font size, 16 px). `None` for percentages and for what is not a
/// length.
fn absolute_length(text: &str) -> Option<(f64, Unit)> {
    let s = text.trim();
    let (x, used) = path_data::parse_number(s).ok()?;
    let (x, unit) = match s[used..].trim() {
        "" | "px" => (x, Unit::Px),
        "em" => (x * 16.0, Unit::Px),
        "ex" => (x * 8.0, Unit::Px),
        u => (x, Unit::from_symbol(u).filter(|u| u.is_css())?),
    };
    x.is_finite().then_some((x, unit))
}

/// Whether an element is an SVG element: in the SVG namespace, or in none (files that
/// forget `xmlns` are read as SVG). Elements of other namespaces are not drawn, nor is
/// anything inside them.
fn is_svg(node: roxmltree::Node) -> bool {
    node.tag_name().namespace().is_none_or(|ns| ns == SVG_NS)
}

impl<'a, 'i> Reader<'a, 'i, '_> {
    fn at(&self, pos: usize) -> (usize, usize) {
        let p = self.xml.text_pos_at(pos);
        (p.row as usize, p.col as usize)
    }

    /// An error at the start of an element.
    fn error_at(&self, node: roxmltree::Node, message: String) -> Error {
        let (line, column) = self.at(node.range().start);
        Error::Syntax {
            line,
            column,
            message,
        }
    }

    /// A problem with an element as a whole: an error when strict, else a warning, and the
    /// element is skipped.
    fn skip(&mut self, node: roxmltree::Node, message: String) -> Result<(), Error> {
        if self.opts.strict {
            return Err(self.error_at(node, message));
        }
        let line = self.at(node.range().start).0;
        self.doc.warnings.push(Warning {
            line: Some(line),
            message: format!("{message}: skipped"),
        });
        Ok(())
    }

    /// A problem in an attribute: an error when strict, else a warning.
    fn problem(
        &mut self,
        node: roxmltree::Node,
        attr: &str,
        e: Option<PathError>,
        what: &str,
    ) -> Result<(), Error> {
        let Some(e) = e else { return Ok(()) };
        // The place of the error itself: the value's start plus the offset inside it (exact
        // when the value has no entity references before that point).
        let range = node
            .attribute_node(attr)
            .map(|a| a.range_value())
            .unwrap_or(node.range());
        let (line, column) = self.at((range.start + e.offset).min(range.end));
        let message = format!("<{}> {attr}: {e} ({what})", node.tag_name().name());
        if self.opts.strict {
            Err(Error::Syntax {
                line,
                column,
                message,
            })
        } else {
            self.doc.warnings.push(Warning {
                line: Some(line),
                message: format!("{message}; kept up to there"),
            });
            Ok(())
        }
    }

    /// A warning at an element (also in strict mode: nothing is lost).
    fn warn(&mut self, node: roxmltree::Node, message: String) {
        let line = self.at(node.range().start).0;
        self.doc.warnings.push(Warning {
            line: Some(line),
            message,
        });
    }

    /// The frame of the root `<svg>`, and the size its percentages refer to.
    fn root_frame(&mut self, root: roxmltree::Node) -> Result<(Frame, DVec2), Error> {
        let vb = self.view_box(root);
        let ar = self.aspect(root);
        let mut given = |a: &str| {
            let v = root.attribute(a)?;
            match absolute_length(v) {
                Some((x, u)) if x > 0.0 => Some((x, u)),
                Some(_) => {
                    self.warn(
                        root,
                        format!("<svg> {a}={v:?} is not positive; read as if absent"),
                    );
                    None
                }
                None => None, // a percentage: of the viewBox, as if absent
            }
        };
        let (w, h) = (given("width"), given("height"));
        let unit = w.or(h).map_or(Unit::Px, |(_, u)| u);
        let in_unit = |(x, u): (f64, Unit)| x * u.factor_to(unit);
        let px = Unit::Px.factor_to(unit);
        // The size of the page in `unit`: as given, else from the viewBox's aspect ratio,
        // else the viewBox's size in px, else 100 x 100 px (as usvg does).
        let size = match (w.map(in_unit), h.map(in_unit), vb) {
            (Some(w), Some(h), _) => DVec2::new(w, h),
            (Some(w), None, Some(vb)) => DVec2::new(w, vb.size.y * w / vb.size.x),
            (None, Some(h), Some(vb)) => DVec2::new(vb.size.x * h / vb.size.y, h),
            (Some(w), None, None) => DVec2::new(w, 100.0 * px),
            (None, Some(h), None) => DVec2::new(100.0 * px, h),
            (None, None, Some(vb)) => vb.size * px,
            (None, None, None) => DVec2::splat(100.0 * px),
        };
        let user = match vb {
            Some(vb) => view_box_transform(&vb, ar, size),
            None => DAffine2::from_scale(DVec2::splat(px)),
        };
        // The root's own transform acts on the viewport (outside the viewBox mapping), about
        // its centre unless `transform-origin` says otherwise.
        let declared = self.sheet.cascade(root);
        let ctx = Context {
            m: DAffine2::IDENTITY,
            viewport: size,
            depth: 0,
            hidden: None,
            inherited: Inherited::default(),
            use_size: (None, None),
        };
        let own = match declared.get(Prop::Transform) {
            Some(t) => {
                let m = self.parse_transform_value(root, t)?;
                let o = self.origin(root, &declared, &ctx, Some(size / 2.0));
                DAffine2::from_translation(o) * m * DAffine2::from_translation(-o)
            }
            None => DAffine2::IDENTITY,
        };
        let flip = DAffine2::from_mat2_translation(
            DMat2::from_cols(DVec2::X, DVec2::NEG_Y),
            DVec2::new(0.0, size.y),
        );
        let attributes = [
            "width",
            "height",
            "viewBox",
            "preserveAspectRatio",
            "transform",
            "transform-origin",
        ]
        .iter()
        // What was ignored (with a warning) is not written back: it would mean the same,
        // and other readers may refuse it.
        .filter(|a| match **a {
            "width" => w.is_some(),
            "height" => h.is_some(),
            "viewBox" => vb.is_some(),
            "preserveAspectRatio" => root
                .attribute("preserveAspectRatio")
                .and_then(parse_aspect_ratio)
                .is_some(),
            _ => true,
        })
        .filter_map(|a| root.attribute(*a).map(|v| (a.to_string(), v.to_string())))
        .collect();
        let mut frame = Frame {
            unit,
            page: Some(size),
            to_model: flip * own * user,
            svg: Some(SvgRoot { attributes }),
        };
        if let Some(o) = root.attribute((BATTEN_NS, "origin")) {
            let v: Vec<f64> = o
                .split_ascii_whitespace()
                .filter_map(|t| t.parse().ok())
                .filter(|x: &f64| x.is_finite())
                .collect();
            if let [x, y] = v[..] {
                // A drawing batten wrote without a page: the model keeps its own origin.
                frame.to_model = DAffine2::from_translation(DVec2::new(x, y)) * frame.to_model;
                frame.page = None;
                let unitless = root.attribute((BATTEN_NS, "unit")) == Some("unitless");
                if unitless && w.is_none() {
                    frame.unit = Unit::Unitless;
                }
                if let Some(svg) = &mut frame.svg {
                    svg.attributes
                        .push(("xmlns:batten".into(), BATTEN_NS.into()));
                    svg.attributes.push(("batten:origin".into(), o.into()));
                    if unitless {
                        svg.attributes
                            .push(("batten:unit".into(), "unitless".into()));
                    }
                }
            } else {
                self.warn(
                    root,
                    format!("batten:origin={o:?} is not two numbers; ignored"),
                );
            }
        }
        let viewport = vb.map_or(size / px, |v| v.size);
        Ok((frame, viewport))
    }

    /// A transform list from an attribute or CSS (CSS's `deg` and `px` are accepted). An
    /// invalid one is the identity, with a warning (an error when strict).
    fn parse_transform_value(
        &mut self,
        node: roxmltree::Node,
        text: &str,
    ) -> Result<DAffine2, Error> {
        match transform::parse_transform(text) {
            Ok(m) => Ok(m),
            Err(e) => {
                let plain = text.replace("deg", "").replace("px", "");
                match transform::parse_transform(&plain) {
                    Ok(m) => Ok(m),
                    Err(_) => {
                        self.problem(node, "transform", Some(e), "transform list ignored")?;
                        Ok(DAffine2::IDENTITY)
                    }
                }
            }
        }
    }

    /// The `transform-origin` point (CSS Transforms 1: one or two of a length, a
    /// percentage of the viewport, or `left`/`center`/`right`/`top`/`bottom`), or `default`
    /// when absent or invalid.
    fn origin(
        &mut self,
        node: roxmltree::Node,
        d: &Declared,
        ctx: &Context,
        default: Option<DVec2>,
    ) -> DVec2 {
        let Some(text) = d.get(Prop::TransformOrigin) else {
            return default.unwrap_or(DVec2::ZERO);
        };
        let vp = ctx.viewport;
        let word = |w: &str, axis: usize| -> Option<(Option<usize>, f64)> {
            Some(match w {
                "left" => (Some(0), 0.0),
                "right" => (Some(0), vp.x),
                "top" => (Some(1), 0.0),
                "bottom" => (Some(1), vp.y),
                "center" => (None, vp[axis] / 2.0),
                _ => {
                    let (x, used) = path_data::parse_number(w).ok()?;
                    let k = match &w[used..] {
                        "%" => vp[axis] / 100.0,
                        "" | "px" => 1.0,
                        u => Unit::from_symbol(u)
                            .filter(|u| u.is_css())?
                            .factor_to(Unit::Px),
                    };
                    (None, x * k)
                }
            })
        };
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        let parsed = match words.as_slice() {
            [a] => word(a, 0).map(|(ax, v)| {
                if ax == Some(1) {
                    DVec2::new(vp.x / 2.0, v)
                } else {
                    DVec2::new(v, vp.y / 2.0)
                }
            }),
            [a, b, ..] => {
                // Keywords may come in either order ("top left").
                match (word(a, 0), word(b, 1)) {
                    (Some((Some(1), y)), _) => word(b, 0).map(|(_, x)| DVec2::new(x, y)),
                    (Some((_, x)), Some((_, y))) => Some(DVec2::new(x, y)),
                    _ => None,
                }
            }
            [] => None,
        };
        parsed.unwrap_or_else(|| {
            self.warn(
                node,
                format!("transform-origin {text:?} is not one or two lengths, percentages or keywords; ignored"),
            );
            default.unwrap_or(DVec2::ZERO)
        })
    }

    fn element(&mut self, node: roxmltree::Node<'a, 'i>, parent: &Context) -> Result<(), Error> {
        self.visits += 1;
        if self.visits > MAX_VISITS {
            return Err(self.error_at(
                node,
                format!("more than {MAX_VISITS} elements visited (through <use> copies?)"),
            ));
        }
        if parent.depth > MAX_DEPTH {
            return self.skip(
                node,
                format!("elements or <use> references nested deeper than {MAX_DEPTH}"),
            );
        }
        if !is_svg(node) {
            return Ok(());
        }
        let name = node.tag_name().name();
        if !DRAWN.contains(&name) {
            // Definitions (defs, symbol, clipPath, mask, marker, pattern, gradients),
            // text, images and unknown elements: nothing of theirs is drawn directly.
            return Ok(());
        }
        let d = self.sheet.cascade(node);
        let mut ctx = parent.clone();
        ctx.depth += 1;
        if d.get(Prop::Display) == Some("none") {
            if !self.opts.keep_hidden {
                return Ok(());
            }
            ctx.hidden.get_or_insert("display: none");
        }
        self.inherit(node, &d, &mut ctx);
        let root = node == self.xml.root_element();
        if !root && let Some(t) = d.get(Prop::Transform) {
            let m = self.parse_transform_value(node, t)?;
            let o = self.origin(node, &d, &ctx, None);
            ctx.m = ctx.m * DAffine2::from_translation(o) * m * DAffine2::from_translation(-o);
        }
        if ctx.m.matrix2.determinant() == 0.0 {
            return Ok(()); // a singular transform draws nothing
        }
        match name {
            "svg" if root => self.children(node, &ctx)?,
            "svg" => self.nested_svg(node, ctx)?,
            "g" | "a" => self.children(node, &ctx)?,
            "switch" => {
                let mut chosen = false;
                for child in node.children().filter(|c| c.is_element()) {
                    if !chosen && self.conditions_hold(child) {
                        chosen = true;
                        self.element(child, &ctx)?;
                    } else if self.opts.keep_hidden {
                        let mut c = ctx.clone();
                        c.hidden.get_or_insert("not chosen by <switch>");
                        self.element(child, &c)?;
                    }
                }
            }
            "use" => self.use_element(node, ctx)?,
            "path" => {
                let d = node.attribute("d").unwrap_or("");
                let (raw, err) = parse_raw(d);
                self.problem(node, "d", err, "path data")?;
                let mut abs = absolutize(&raw);
                // Relative coordinates can add up past the range of f64.
                if let Some(i) = path_data::first_non_finite(&abs) {
                    abs.truncate(i);
                    let e = PathError {
                        offset: d.len(),
                        kind: path_data::PathErrorKind::NumberOutOfRange,
                    };
                    self.problem(
                        node,
                        "d",
                        Some(e),
                        "relative coordinates add up past the range of f64",
                    )?;
                }
                let subpaths = subpaths_from(&abs);
                self.push(node, subpaths, &ctx)?;
            }
            _ => {
                if let Some(subpaths) = self.shape(node, name, &ctx)? {
                    self.push(node, subpaths, &ctx)?;
                }
            }
        }
        Ok(())
    }

    fn children(&mut self, node: roxmltree::Node<'a, 'i>, ctx: &Context) -> Result<(), Error> {
        for child in node.children().filter(|c| c.is_element()) {
            self.element(child, ctx)?;
        }
        Ok(())
    }

    /// The inherited properties an element declares, applied to its context.
    fn inherit(&mut self, node: roxmltree::Node, d: &Declared, ctx: &mut Context) {
        let i = &mut ctx.inherited;
        match d.get(Prop::Visibility) {
            Some("hidden") | Some("collapse") => i.visible = false,
            Some("visible") => i.visible = true,
            _ => {}
        }
        if let Some(c) = d.get(Prop::Color).filter(|c| *c != "inherit") {
            i.color = c.into();
        }
        for (p, slot) in [
            (Prop::Fill, &mut i.fill),
            (Prop::Stroke, &mut i.stroke),
            (Prop::StrokeWidth, &mut i.stroke_width),
            (Prop::FillRule, &mut i.fill_rule),
        ] {
            match d.get(p) {
                None | Some("inherit") => {}
                Some("currentColor") => *slot = i.color.clone(),
                Some(v) => *slot = v.into(),
            }
        }
        if let Some(f) = d.get(Prop::FontSize)
            && let Ok((x, used)) = path_data::parse_number(f)
        {
            let k = match &f[used..] {
                "em" => Some(i.font_size),
                "ex" => Some(i.font_size / 2.0),
                "%" => Some(i.font_size / 100.0),
                "" | "px" => Some(1.0),
                u => Unit::from_symbol(u)
                    .filter(|u| u.is_css())
                    .map(|u| u.factor_to(Unit::Px)),
            };
            if let Some(k) = k.filter(|k| x * k > 0.0 && (x * k).is_finite()) {
                i.font_size = x * k;
            }
        }
        if node.attribute((INKSCAPE_NS, "groupmode")) == Some("layer") {
            let label = node
                .attribute((INKSCAPE_NS, "label"))
                .or_else(|| node.attribute("id"))
                .unwrap_or("layer");
            i.layer = Some(label.into());
        }
    }

    /// `<switch>`'s test of a child: `requiredExtensions` names nothing batten supports,
    /// `requiredFeatures` holds when every feature is an SVG 1.1 feature string (batten
    /// reads the geometry of all of them), `systemLanguage` when one of its languages is one
    /// of the user's or starts with one followed by `-` (SVG 1.1 section 5.8.5).
    fn conditions_hold(&self, node: roxmltree::Node) -> bool {
        // Only graphics and container elements take part (an unknown element is passed
        // over, as usvg does); text, images and foreign objects count, though batten reads
        // no geometry from them.
        let name = node.tag_name().name();
        let renderable =
            DRAWN.contains(&name) || ["text", "image", "foreignObject"].contains(&name);
        if !is_svg(node) || !renderable || node.attribute("requiredExtensions").is_some() {
            return false;
        }
        if let Some(f) = node.attribute("requiredFeatures")
            && !f
                .split_ascii_whitespace()
                .all(|f| f.starts_with("http://www.w3.org/TR/SVG11/feature#"))
        {
            return false;
        }
        match node.attribute("systemLanguage") {
            None => true,
            Some(langs) => langs.split(',').map(str::trim).any(|lang| {
                self.opts.languages.iter().any(|u| {
                    lang == u
                        || lang
                            .strip_prefix(u.as_str())
                            .is_some_and(|rest| rest.starts_with('-'))
                })
            }),
        }
    }

    /// A nested `<svg>`: a new viewport at `x`, `y` of `width` x `height` (100% by
    /// default, or the referencing `<use>`'s size), with its `viewBox`.
    fn nested_svg(&mut self, node: roxmltree::Node<'a, 'i>, mut ctx: Context) -> Result<(), Error> {
        let x = self.length(node, "x", Axis::X, &ctx).unwrap_or(0.0);
        let y = self.length(node, "y", Axis::Y, &ctx).unwrap_or(0.0);
        let w = ctx
            .use_size
            .0
            .or_else(|| self.length(node, "width", Axis::X, &ctx))
            .unwrap_or(ctx.viewport.x);
        let h = ctx
            .use_size
            .1
            .or_else(|| self.length(node, "height", Axis::Y, &ctx))
            .unwrap_or(ctx.viewport.y);
        if !(w > 0.0 && h > 0.0) {
            return Ok(()); // a viewport of no size draws nothing
        }
        ctx.m *= DAffine2::from_translation(DVec2::new(x, y));
        ctx.viewport = DVec2::new(w, h);
        if let Some(vb) = self.view_box(node) {
            let ar = self.aspect(node);
            ctx.m *= view_box_transform(&vb, ar, DVec2::new(w, h));
            ctx.viewport = vb.size;
        }
        ctx.use_size = (None, None);
        self.children(node, &ctx)
    }

    /// An element's `preserveAspectRatio`; an invalid one is the initial value, with a
    /// warning.
    fn aspect(&mut self, node: roxmltree::Node) -> AspectRatio {
        let Some(v) = node.attribute("preserveAspectRatio") else {
            return AspectRatio::default();
        };
        parse_aspect_ratio(v).unwrap_or_else(|| {
            self.warn(
                node,
                format!(
                    "<{}> preserveAspectRatio={v:?} is not [defer] <align> [meet|slice]; xMidYMid meet used",
                    node.tag_name().name()
                ),
            );
            AspectRatio::default()
        })
    }

    /// A `viewBox` attribute; an invalid one is absent, with a warning.
    fn view_box(&mut self, node: roxmltree::Node) -> Option<viewport::ViewBox> {
        let v = node.attribute("viewBox")?;
        let vb = parse_view_box(v);
        if vb.is_none() {
            self.warn(
                node,
                format!(
                    "<{}> viewBox={v:?} is not four numbers with a positive size; ignored",
                    node.tag_name().name()
                ),
            );
        }
        vb
    }

    fn use_element(
        &mut self,
        node: roxmltree::Node<'a, 'i>,
        mut ctx: Context,
    ) -> Result<(), Error> {
        let href = node
            .attribute("href")
            .or_else(|| node.attribute(("http://www.w3.org/1999/xlink", "href")));
        let Some(href) = href else {
            return Ok(());
        };
        let Some(id) = href.trim().strip_prefix('#') else {
            return self.skip(
                node,
                format!("<use> of {href:?}: only references into the same file are read"),
            );
        };
        let Some(&target) = self.ids.get(id) else {
            return self.skip(node, format!("<use> of unknown id '{id}'"));
        };
        if target == node || target.ancestors().any(|a| a == node) {
            return self.skip(
                node,
                format!("<use> reference cycle: '{id}' contains the <use>"),
            );
        }
        if node.ancestors().any(|a| a == target) || !self.visiting.insert(target.id()) {
            return self.skip(node, format!("<use> reference cycle through '{id}'"));
        }
        let x = self.length(node, "x", Axis::X, &ctx).unwrap_or(0.0);
        let y = self.length(node, "y", Axis::Y, &ctx).unwrap_or(0.0);
        ctx.m *= DAffine2::from_translation(DVec2::new(x, y));
        let width = self.length(node, "width", Axis::X, &ctx);
        let height = self.length(node, "height", Axis::Y, &ctx);
        let result = match target.tag_name().name() {
            "symbol" if is_svg(target) => {
                // The symbol's own properties, then a viewport of the <use>'s size.
                let d = self.sheet.cascade(target);
                if d.get(Prop::Display) == Some("none") {
                    if !self.opts.keep_hidden {
                        self.visiting.remove(&target.id());
                        return Ok(());
                    }
                    ctx.hidden.get_or_insert("display: none");
                }
                self.inherit(target, &d, &mut ctx);
                let size = DVec2::new(
                    width.unwrap_or(ctx.viewport.x),
                    height.unwrap_or(ctx.viewport.y),
                );
                // A symbol's own `transform` (SVG 2) is ignored, as SVG 1.1 and usvg do.
                if size.x > 0.0 && size.y > 0.0 {
                    if let Some(vb) = self.view_box(target) {
                        let ar = self.aspect(target);
                        ctx.m *= view_box_transform(&vb, ar, size);
                        ctx.viewport = vb.size;
                    } else {
                        ctx.viewport = size;
                    }
                    ctx.depth += 1;
                    self.children(target, &ctx)
                } else {
                    Ok(())
                }
            }
            "svg" => {
                ctx.use_size = (width, height);
                self.element(target, &ctx)
            }
            _ => {
                ctx.use_size = (None, None);
                self.element(target, &ctx)
            }
        };
        self.visiting.remove(&target.id());
        result
    }

    /// Why a shape with this context is not drawn, if it is not.
    fn hidden(&self, ctx: &Context) -> Option<&'static str> {
        if ctx.hidden.is_some() {
            return ctx.hidden;
        }
        if !ctx.inherited.visible {
            return Some("visibility: hidden");
        }
        if !self.paints(&ctx.inherited.fill) && !self.paints(&ctx.inherited.stroke) {
            return Some("no fill and no stroke");
        }
        None
    }

    /// Whether a `fill` or `stroke` value paints: not `none`, and a `url(#id)` that points
    /// nowhere paints only with a fallback colour.
    fn paints(&self, paint: &str) -> bool {
        let p = paint.trim();
        if p == "none" {
            return false;
        }
        if let Some(rest) = p.strip_prefix("url(") {
            let Some(end) = rest.find(')') else {
                return false;
            };
            let id = rest[..end].trim().trim_matches(['"', '\'']);
            let found = id
                .strip_prefix('#')
                .is_some_and(|id| self.ids.contains_key(id));
            let fallback = rest[end + 1..].trim();
            return found || (!fallback.is_empty() && fallback != "none");
        }
        true
    }

    fn push(
        &mut self,
        node: roxmltree::Node,
        subpaths: Vec<Subpath>,
        ctx: &Context,
    ) -> Result<(), Error> {
        if subpaths.is_empty() {
            return Ok(());
        }
        let hidden = self.hidden(ctx);
        if hidden.is_some() && !self.opts.keep_hidden {
            return Ok(());
        }
        // `<use>` multiplies what it references: a few nested references to references
        // make billions of copies from a small file. The total is bounded.
        self.points += subpaths
            .iter()
            .flat_map(|s| &s.segments)
            .map(crate::io::control_point_count)
            .sum::<usize>();
        if self.points > crate::io::MAX_CONTROL_POINTS {
            return Err(self.error_at(
                node,
                format!(
                    "more than {} control points in the document (through <use> copies?)",
                    crate::io::MAX_CONTROL_POINTS
                ),
            ));
        }
        let m = ctx.m;
        let subpaths = if m == DAffine2::IDENTITY {
            subpaths
        } else {
            let m3 = to_3d(m);
            subpaths.iter().map(|s| s.transformed(&m3)).collect()
        };
        let mut metadata = vec![(
            "svg:element".to_string(),
            node.tag_name().name().to_string(),
        )];
        if let Some(c) = node.attribute("class") {
            metadata.push(("class".into(), c.into()));
        }
        let i = &ctx.inherited;
        if let Some(l) = &i.layer {
            metadata.push(("layer".into(), l.to_string()));
        }
        // A paint that paints nothing (a reference to nothing, without a fallback) is kept
        // as `none`.
        let paint = |v: &Rc<str>| {
            if self.paints(v) {
                v.to_string()
            } else {
                "none".into()
            }
        };
        for (k, v) in [
            ("svg:fill", paint(&i.fill)),
            ("svg:stroke", paint(&i.stroke)),
            ("svg:stroke-width", i.stroke_width.to_string()),
            ("svg:fill-rule", i.fill_rule.to_string()),
        ] {
            metadata.push((k.into(), v));
        }
        if let Some(h) = hidden {
            metadata.push(("svg:hidden".into(), h.into()));
        }
        self.doc.paths.push(Path {
            name: node.attribute("id").map(str::to_string),
            subpaths,
            metadata,
            source: Some(CurveSource {
                kind: CurveKind::Bezier,
                degree: 3,
                rational: false,
            }),
        });
        Ok(())
    }

    /// A length attribute in user units: a number with an optional absolute unit (px, in,
    /// cm, mm, pt, pc; CSS: 1in = 96px), `em`/`ex` from the inherited `font-size` (default
    /// 16; ex = em / 2), or a percentage of the viewport (width for x, height for y, the
    /// normalized diagonal for radii). Other units: `None`.
    fn length(&self, node: roxmltree::Node, attr: &str, axis: Axis, ctx: &Context) -> Option<f64> {
        let s = node.attribute(attr)?.trim();
        // An SVG number (exponents included: "1e3px"), then the unit.
        let (x, used) = path_data::parse_number(s).ok()?;
        let unit = s[used..].trim();
        let vp = ctx.viewport;
        let k = match unit {
            "" | "px" => 1.0,
            "em" => ctx.inherited.font_size,
            "ex" => ctx.inherited.font_size / 2.0,
            "%" => {
                let base = match axis {
                    Axis::X => vp.x,
                    Axis::Y => vp.y,
                    Axis::Diagonal => ((vp.x * vp.x + vp.y * vp.y) / 2.0).sqrt(),
                };
                base / 100.0
            }
            u => Unit::from_symbol(u)
                .filter(|u| u.is_css())?
                .factor_to(Unit::Px),
        };
        Some(x * k).filter(|x| x.is_finite())
    }

    /// The basic shapes, by the SVG 2 rules. `None` when the shape is not rendered.
    fn shape(
        &mut self,
        node: roxmltree::Node,
        name: &str,
        ctx: &Context,
    ) -> Result<Option<Vec<Subpath>>, Error> {
        // A length that is present but not a finite number in a known unit (NaN, inf, 1e999,
        // "3furlongs") counts as missing, as renderers do; say so.
        for a in [
            "x", "y", "width", "height", "rx", "ry", "cx", "cy", "r", "x1", "y1", "x2", "y2",
        ] {
            if node.attribute(a).is_some() && self.length(node, a, Axis::Diagonal, ctx).is_none() {
                let (line, _) = self.at(node.range().start);
                self.doc.warnings.push(Warning {
                    line: Some(line),
                    message: format!(
                        "<{name}> {a}={:?} is not a finite length; read as missing",
                        node.attribute(a).unwrap_or("")
                    ),
                });
            }
        }
        let num = |a: &str| {
            let axis = match a {
                "x" | "cx" | "x1" | "x2" | "width" | "rx" => Axis::X,
                "y" | "cy" | "y1" | "y2" | "height" | "ry" => Axis::Y,
                _ => Axis::Diagonal,
            };
            self.length(node, a, axis, ctx)
        };
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        Ok(match name {
            "rect" => {
                let (x, y) = (num("x").unwrap_or(0.0), num("y").unwrap_or(0.0));
                let (w, h) = (num("width").unwrap_or(0.0), num("height").unwrap_or(0.0));
                if !(w > 0.0 && h > 0.0) {
                    return Ok(None);
                }
                // rx/ry: "auto" takes the other; both clamp to half the size.
                let (rx0, ry0) = (
                    num("rx").filter(|r| *r >= 0.0),
                    num("ry").filter(|r| *r >= 0.0),
                );
                let (rx, ry) = match (rx0, ry0) {
                    (Some(a), Some(b)) => (a, b),
                    (Some(a), None) => (a, a),
                    (None, Some(b)) => (b, b),
                    (None, None) => (0.0, 0.0),
                };
                let (rx, ry) = (rx.min(w / 2.0), ry.min(h / 2.0));
                let mut segs = Vec::new();
                if rx > 0.0 && ry > 0.0 {
                    let quarter = |cx: f64, cy: f64, start: f64| {
                        Segment::Arc(Arc {
                            center: v(cx, cy),
                            u: v(rx, 0.0),
                            v: v(0.0, ry),
                            start,
                            sweep: std::f64::consts::FRAC_PI_2,
                        })
                    };
                    use std::f64::consts::{FRAC_PI_2, PI};
                    segs.push(Segment::Line([v(x + rx, y), v(x + w - rx, y)]));
                    segs.push(quarter(x + w - rx, y + ry, -FRAC_PI_2));
                    segs.push(Segment::Line([v(x + w, y + ry), v(x + w, y + h - ry)]));
                    segs.push(quarter(x + w - rx, y + h - ry, 0.0));
                    segs.push(Segment::Line([v(x + w - rx, y + h), v(x + rx, y + h)]));
                    segs.push(quarter(x + rx, y + h - ry, FRAC_PI_2));
                    segs.push(Segment::Line([v(x, y + h - ry), v(x, y + ry)]));
                    segs.push(quarter(x + rx, y + ry, PI));
                    segs.retain(|s| !matches!(s, Segment::Line([a, b]) if a == b));
                } else {
                    let c = [v(x, y), v(x + w, y), v(x + w, y + h), v(x, y + h), v(x, y)];
                    segs.extend(c.windows(2).map(|p| Segment::Line([p[0], p[1]])));
                }
                Some(vec![Subpath::new(segs, true)])
            }
            "circle" | "ellipse" => {
                let (cx, cy) = (num("cx").unwrap_or(0.0), num("cy").unwrap_or(0.0));
                let (rx, ry) = if name == "circle" {
                    let r = num("r").unwrap_or(0.0);
                    (r, r)
                } else {
                    // Negative radii are invalid (SVG 2) and count as "auto", like absent ones.
                    let (a, b) = (
                        num("rx").filter(|r| *r >= 0.0),
                        num("ry").filter(|r| *r >= 0.0),
                    );
                    (a.or(b).unwrap_or(0.0), b.or(a).unwrap_or(0.0))
                };
                if !(rx > 0.0 && ry > 0.0) {
                    return Ok(None);
                }
                let arc = Arc {
                    center: v(cx, cy),
                    u: v(rx, 0.0),
                    v: v(0.0, ry),
                    start: 0.0,
                    sweep: std::f64::consts::TAU,
                };
                Some(vec![Subpath::new(vec![Segment::Arc(arc)], true)])
            }
            "line" => {
                let (a, b) = (
                    v(num("x1").unwrap_or(0.0), num("y1").unwrap_or(0.0)),
                    v(num("x2").unwrap_or(0.0), num("y2").unwrap_or(0.0)),
                );
                Some(vec![Subpath::new(vec![Segment::Line([a, b])], false)])
            }
            _ => {
                let (pts, err) = transform::parse_points(node.attribute("points").unwrap_or(""));
                self.problem(node, "points", err, "points list")?;
                if pts.len() < 2 {
                    return Ok(None);
                }
                let mut p: Vec<DVec3> = pts.iter().map(|q| q.extend(0.0)).collect();
                let closed = name == "polygon";
                if closed {
                    p.push(p[0]);
                }
                Some(vec![Subpath::new(
                    p.windows(2).map(|w| Segment::Line([w[0], w[1]])).collect(),
                    closed,
                )])
            }
        })
    }
}

/// The model's subpaths from absolute segments: lines, quadratic and cubic Bezier
/// segments, elliptical arcs (straight lines for zero radii, nothing for equal end points),
/// and a closing line where `Z` returns to a start the path is not at. Segments with
/// non-finite coordinates are left out (the reader truncates at them and reports it).
pub fn subpaths_from(segs: &[AbsSegment]) -> Vec<Subpath> {
    let v = |p: [f64; 2]| DVec3::new(p[0], p[1], 0.0);
    let mut out = Vec::new();
    let mut cur: Vec<Segment> = Vec::new();
    let (mut at, mut start) = ([0.0; 2], [0.0; 2]);
    let flush = |cur: &mut Vec<Segment>, out: &mut Vec<Subpath>, closed: bool| {
        if !cur.is_empty() {
            out.push(Subpath::new(std::mem::take(cur), closed));
        }
    };
    for s in segs {
        match *s {
            AbsSegment::MoveTo(p) => {
                flush(&mut cur, &mut out, false);
                at = p;
                start = p;
            }
            AbsSegment::LineTo(p) => {
                cur.push(Segment::Line([v(at), v(p)]));
                at = p;
            }
            AbsSegment::CubicTo(c1, c2, p) => {
                cur.extend(bez(vec![v(at), v(c1), v(c2), v(p)]));
                at = p;
            }
            AbsSegment::QuadTo(c, p) => {
                cur.extend(bez(vec![v(at), v(c), v(p)]));
                at = p;
            }
            AbsSegment::ArcTo {
                rx,
                ry,
                rotation,
                large_arc,
                sweep,
                to,
            } => {
                if at != to {
                    match Arc::from_svg_endpoint(at, [rx, ry], rotation, large_arc, sweep, to) {
                        Some(a) => cur.push(Segment::Arc(a)),
                        None => cur.push(Segment::Line([v(at), v(to)])),
                    }
                }
                at = to;
            }
            AbsSegment::ClosePath => {
                if at != start {
                    cur.push(Segment::Line([v(at), v(start)]));
                }
                if cur.is_empty() {
                    // "M x y Z": a closed subpath of one point, drawn as nothing.
                    continue;
                }
                flush(&mut cur, &mut out, true);
                at = start;
            }
        }
    }
    flush(&mut cur, &mut out, false);
    out
}

fn bez(points: Vec<DVec3>) -> Option<Segment> {
    Segment::bezier(points).ok()
}
