//! `include/planscope.h` is what cbindgen generates from the crate: a change to the ABI that
//! leaves the header behind fails here. `PLANSCOPE_WRITE_HEADER=1 cargo test -p planscope-capi
//! --test header` rewrites it.

use std::path::Path;

#[test]
fn the_c_header_is_cbindgens() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut out);
    let header = dir.join("include/planscope.h");
    if std::env::var_os("PLANSCOPE_WRITE_HEADER").is_some() {
        std::fs::write(&header, &out).expect("write the header");
    }
    let kept = std::fs::read(&header).unwrap_or_default();
    assert!(
        kept == out,
        "include/planscope.h is not what cbindgen generates: rerun with PLANSCOPE_WRITE_HEADER=1"
    );
    let text = String::from_utf8(out).expect("UTF-8");
    for f in [
        "planscope_log_open",
        "planscope_log_close",
        "planscope_problem_is_valid",
    ] {
        assert!(text.contains(f), "{f} is not in the header");
    }
}
