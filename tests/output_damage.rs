//! Output that cannot be damaged silently: `--precision` rounds to decimal places (never
//! more than the written rounding implies), and any name goes through every writer into a
//! file that the project's readers and standard parsers (roxmltree, serde_json) accept.

use batten::io::{gltf, obj, svg};
use batten::{DVec3, Path, Segment, Subpath};
use proptest::prelude::*;

fn line_path(name: Option<String>) -> Path {
    let mut p = Path::new(vec![Subpath::new(
        vec![Segment::Line([
            DVec3::new(1e-3, 1234.5678, 0.0),
            DVec3::new(98765.4321, 1e6, 0.0),
        ])],
        false,
    )]);
    p.name = name;
    p
}

fn d_numbers(text: &str) -> Vec<f64> {
    let d = text
        .split(" d=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    d.split(|c: char| c.is_ascii_alphabetic() && c != 'e' || c == ' ' || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn precision_is_decimal_places() {
    for (places, expected) in [
        (None, [1e-3, 1234.5678, 98765.4321, 1e6]),
        (Some(4), [1e-3, 1234.5678, 98765.4321, 1e6]),
        (Some(2), [0.0, 1234.57, 98765.43, 1e6]),
        (Some(0), [0.0, 1235.0, 98765.0, 1e6]),
    ] {
        let opts = svg::WriteOptions::default().with_precision(places);
        let (text, _) = svg::to_string(&[line_path(None)], &svg::user_space(), &opts).unwrap();
        assert_eq!(d_numbers(&text), expected, "{places:?}: {text}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn any_name_survives_every_writer(name in any::<String>()) {
        let paths = [line_path(Some(name.clone()))];
        // SVG: a standard XML parser and batten's reader accept it; the id is the name with
        // what XML 1.0 forbids replaced.
        let (text, _) = svg::to_string(&paths, &svg::user_space(), &svg::WriteOptions::default()).unwrap();
        let xml = roxmltree::Document::parse(&text);
        prop_assert!(xml.is_ok(), "{:?}: {}", xml.err(), text);
        let expected: String = name
            .chars()
            .map(|c| if ((c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r')) || c == '\u{FFFE}' || c == '\u{FFFF}' { '\u{FFFD}' } else { c })
            .collect();
        let xml = xml.unwrap();
        let id = xml.descendants().find(|n| n.has_tag_name("path")).and_then(|n| n.attribute("id"));
        prop_assert_eq!(id, Some(expected.as_str()));
        let back = svg::read(&text, &svg::ReadOptions::default());
        prop_assert!(back.is_ok(), "{:?}", back.err());
        prop_assert_eq!(back.unwrap().paths.len(), 1);
        // glTF: valid JSON, and the name comes back as it was.
        let out = gltf::write(&paths, &batten::io::Frame::default(), &gltf::WriteOptions::default().with_layout(gltf::Layout::Embedded)).unwrap();
        prop_assert!(serde_json::from_slice::<serde_json::Value>(&out.main).is_ok());
        let doc = gltf::read(&out.main, &gltf::ReadOptions::default()).unwrap();
        prop_assert_eq!(doc.paths[0].name.as_deref(), Some(name.as_str()));
        // OBJ: batten reads its own output back, with the same geometry.
        let text = obj::to_string(&paths, &batten::io::Frame::default(), &obj::WriteOptions::default()).unwrap();
        let doc = obj::read(&text);
        prop_assert!(doc.is_ok(), "{:?}: {}", doc.err(), text);
        let doc = doc.unwrap();
        prop_assert_eq!(doc.paths.len(), 1, "{}", text);
        prop_assert_eq!(&doc.paths[0].subpaths, &paths[0].subpaths);
    }
}
