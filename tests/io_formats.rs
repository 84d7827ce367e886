//! `io::read_file` / `io::write_file`: the format from the extension.

use batten::io::{self, Format};

#[test]
fn read_file_and_write_file_choose_by_extension() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("io-by-extension");
    std::fs::create_dir_all(&dir).unwrap();
    let src = io::read_file(std::path::Path::new("formats/obj/wave.obj"), None).unwrap();
    for ext in ["svg", "obj", "gltf", "glb", "dxf"] {
        let p = dir.join(format!("wave.{ext}"));
        io::write_file(&p, &src, &io::WriteOptions::default()).unwrap();
        let back = io::read_file(&p, None).unwrap();
        assert_eq!(back.paths.len(), 1, "{ext}");
        assert_eq!(Format::from_path(&p).unwrap().extension(), ext);
    }
    let unknown = dir.join("wave.xyz");
    let e = io::write_file(&unknown, &src, &io::WriteOptions::default()).unwrap_err();
    assert!(e.to_string().contains("unknown format"), "{e}");
    assert!(!unknown.exists());
}
