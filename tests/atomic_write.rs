//! `io::write_file` and `io::write_atomic`: a write that fails part-way leaves the old file
//! byte for byte and no temporary file; a complete one replaces it.

use batten::io::{self, Format};
use std::io::Write;
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("atomic-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn leftovers(d: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("batten-tmp"))
        .collect()
}

#[test]
fn a_write_interrupted_mid_way_leaves_the_old_file() {
    let d = scratch("interrupted");
    let out = d.join("wave.svg");
    let doc = io::read_file("formats/obj/wave.obj".as_ref(), None).unwrap();
    io::write_file(&out, &doc, &io::WriteOptions::default()).unwrap();
    let before = std::fs::read(&out).unwrap();
    assert!(before.len() > 100);
    // Half the bytes of another document, then a failure (a full disk, a signal).
    let other = io::read_file("formats/obj/bezier.obj".as_ref(), None).unwrap();
    let (bytes, _) = io::write_bytes(&other, Format::Svg, &io::WriteOptions::default()).unwrap();
    let mut seen_tmp = None;
    let r = io::write_atomic(&out, |f, tmp| {
        seen_tmp = Some(tmp.to_path_buf());
        f.write_all(&bytes[..bytes.len() / 2])?;
        Err(std::io::Error::other("interrupted"))
    });
    assert_eq!(r.unwrap_err().to_string(), "interrupted");
    assert_eq!(
        std::fs::read(&out).unwrap(),
        before,
        "the old file is intact"
    );
    let tmp = seen_tmp.unwrap();
    assert_eq!(tmp.parent(), Some(d.as_path()), "written beside the target");
    assert!(!tmp.exists() && leftovers(&d).is_empty());
    // A complete write replaces the file.
    io::write_file(&out, &other, &io::WriteOptions::default()).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), bytes);
    assert!(leftovers(&d).is_empty());
}

#[test]
fn temporary_names_are_not_guessable() {
    let d = scratch("names");
    let out = d.join("a.obj");
    let mut names = Vec::new();
    for _ in 0..3 {
        io::write_atomic(&out, |_, tmp| {
            names.push(tmp.file_name().unwrap().to_string_lossy().into_owned());
            Ok(())
        })
        .unwrap();
    }
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 3, "{names:?}");
    assert!(
        names
            .iter()
            .all(|n| n.starts_with(".a.obj.") && n.ends_with(".batten-tmp"))
    );
}
