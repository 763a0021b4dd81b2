//! Atomic writes.
#![allow(clippy::unwrap_used)] // tests

use hexfleet_core::io::write_atomic;

#[test]
fn write_atomic_replaces_the_file_and_leaves_no_temporary() {
    let dir = std::env::temp_dir().join(format!("hexfleet-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    write_atomic(&path, b"first").unwrap();
    write_atomic(&path, b"second, longer").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"second, longer");
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("plan.json")]);
    // A folder that does not exist is an error, not a panic, and writes nothing.
    assert!(write_atomic(&dir.join("missing/plan.json"), b"x").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
