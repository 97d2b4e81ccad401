//! The committed header `include/foresight.h` is what cbindgen generates from `src/lib.rs`
//! now. Regenerate it with `FORESIGHT_BLESS=1 cargo test -p foresight-c --test header`.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses src/lib.rs")
        .write(&mut generated);
    let path = dir.join("../../include/foresight.h");
    if std::env::var_os("FORESIGHT_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is out of date: run FORESIGHT_BLESS=1 cargo test -p foresight-c --test header",
        path.display()
    );
}
