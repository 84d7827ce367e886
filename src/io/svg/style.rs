//! CSS for the SVG reader: the cascade of presentation attributes, `<style>` sheets and
//! `style` attributes, for the few properties batten uses (what is drawn, the transform,
//! and the paint kept as metadata). Sheets are parsed by `simplecss`, the parser usvg uses.
//!
//! The cascade follows CSS 2.2 section 6.4: presentation attributes first (they count as
//! author rules of specificity 0 that precede the sheets), then sheet rules by specificity
//! and order, then the `style` attribute; an `!important` declaration beats every normal
//! one, and among important ones the `style` attribute wins.

use simplecss::{AttributeOperator, PseudoClass, StyleSheet};

/// The properties the reader resolves, in the order of [`Declared`]'s slots.
pub(super) const PROPERTIES: [&str; 10] = [
    "display",
    "visibility",
    "transform",
    "transform-origin",
    "fill",
    "stroke",
    "stroke-width",
    "fill-rule",
    "color",
    "font-size",
];

/// A slot of [`PROPERTIES`].
#[derive(Clone, Copy)]
pub(super) enum Prop {
    Display = 0,
    Visibility,
    Transform,
    TransformOrigin,
    Fill,
    Stroke,
    StrokeWidth,
    FillRule,
    Color,
    FontSize,
}

/// The properties of [`PROPERTIES`] one element declares (after the cascade), `None` where
/// nothing declares them.
#[derive(Clone, Debug, Default)]
pub(super) struct Declared {
    values: [Option<String>; PROPERTIES.len()],
}

impl Declared {
    /// The cascaded value, trimmed; `None` when not declared.
    pub(super) fn get(&self, p: Prop) -> Option<&str> {
        self.values[p as usize].as_deref()
    }
}

/// The style sheets of a document.
pub(super) struct Sheet<'a> {
    sheet: StyleSheet<'a>,
}

/// An element as `simplecss` matches selectors against it.
#[derive(Clone, Copy)]
struct El<'a, 'i>(roxmltree::Node<'a, 'i>);

impl simplecss::Element for El<'_, '_> {
    fn parent_element(&self) -> Option<Self> {
        self.0.parent_element().map(El)
    }

    fn prev_sibling_element(&self) -> Option<Self> {
        self.0.prev_sibling_element().map(El)
    }

    fn has_local_name(&self, name: &str) -> bool {
        self.0.tag_name().name() == name
    }

    fn attribute_matches(&self, local_name: &str, operator: AttributeOperator<'_>) -> bool {
        self.0
            .attributes()
            .find(|a| a.name() == local_name)
            .is_some_and(|a| operator.matches(a.value()))
    }

    fn pseudo_class_matches(&self, class: PseudoClass<'_>) -> bool {
        match class {
            PseudoClass::FirstChild => self.0.prev_sibling_element().is_none(),
            _ => false,
        }
    }
}

impl<'a> Sheet<'a> {
    /// The rules of every `<style>` element whose `type` is absent, empty or `text/css`
    /// (others are skipped, as renderers do). A sheet applies to the whole document,
    /// wherever the `<style>` element is.
    pub(super) fn of(xml: &'a roxmltree::Document<'_>) -> Sheet<'a> {
        let mut sheet = StyleSheet::new();
        for node in xml.descendants() {
            if node.is_element()
                && node.tag_name().name() == "style"
                && node
                    .attribute("type")
                    .is_none_or(|t| t.is_empty() || t == "text/css")
            {
                for text in node.children().filter_map(|c| c.text()) {
                    sheet.parse_more(text);
                }
            }
        }
        Sheet { sheet }
    }

    /// Whether there are no rules (most files): the cascade then needs no matching.
    fn is_empty(&self) -> bool {
        self.sheet.rules.is_empty()
    }

    /// The cascaded values of [`PROPERTIES`] on an element.
    pub(super) fn cascade(&self, node: roxmltree::Node) -> Declared {
        // Priority: (important, origin: 0 attribute, 1 sheet, 2 style attribute, rule order).
        let mut best: [Option<(bool, u8, usize)>; PROPERTIES.len()] = Default::default();
        let mut out = Declared::default();
        let mut set = |name: &str, value: &str, key: (bool, u8, usize)| {
            let Some(i) = PROPERTIES.iter().position(|p| *p == name) else {
                return;
            };
            let value = value.trim();
            if value.is_empty() {
                return;
            }
            if best[i].is_none_or(|b| key >= b) {
                best[i] = Some(key);
                out.values[i] = Some(value.to_string());
            }
        };
        for a in node.attributes() {
            if a.namespace().is_none() {
                set(a.name(), a.value(), (false, 0, 0));
            }
        }
        if !self.is_empty() {
            let el = El(node);
            // simplecss keeps the rules sorted by specificity, document order within one.
            for (k, rule) in self.sheet.rules.iter().enumerate() {
                if rule.selector.matches(&el) {
                    for d in &rule.declarations {
                        set(d.name, d.value, (d.important, 1, k));
                    }
                }
            }
        }
        if let Some(style) = node.attribute("style") {
            for d in simplecss::DeclarationTokenizer::from(style) {
                set(d.name, d.value, (d.important, 2, 0));
            }
        }
        out
    }
}
