//! The `serde` and `mint` features: the model and the reports serialize, glam's vectors
//! convert to and from mint's. Run by `.ci/run` with `--features serde,mint`.
#![cfg(all(feature = "serde", feature = "mint"))]

use batten::continuity::{Tolerances, analyze};
use batten::io;
use batten::{DVec3, Segment};
use serde_json::Value;

#[test]
fn a_document_and_its_joint_reports_serialize() {
    let doc = io::read_file("formats/svg/arcs.svg".as_ref(), None).unwrap();
    let json: Value = serde_json::to_value(&doc).unwrap();
    let first = &json["paths"][0]["subpaths"][0]["segments"][0];
    // The first segment of arcs.svg is an elliptical arc, kept as one.
    let Segment::Arc(a) = &doc.paths[0].subpaths[0].segments[0] else {
        panic!("not an arc")
    };
    assert_eq!(
        first["Arc"]["center"],
        serde_json::json!([a.center.x, a.center.y, a.center.z])
    );
    assert_eq!(first["Arc"]["sweep"], serde_json::json!(a.sweep));
    assert_eq!(json["frame"]["unit"], "Px");
    let joints = analyze(&doc.paths[0].subpaths[0], &Tolerances::for_size(doc.size()));
    let j: Value = serde_json::to_value(&joints).unwrap();
    assert_eq!(j.as_array().unwrap().len(), joints.len());
    assert_eq!(
        j[0]["continuity"],
        serde_json::json!(format!("{:?}", joints[0].continuity))
    );
}

#[test]
fn vectors_convert_through_mint() {
    let m: mint::Vector3<f64> = DVec3::new(1.0, 2.0, 3.0).into();
    assert_eq!((m.x, m.y, m.z), (1.0, 2.0, 3.0));
    assert_eq!(DVec3::from(m), DVec3::new(1.0, 2.0, 3.0));
}
