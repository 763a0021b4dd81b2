//! Atomic file writes.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary file in the same folder is
/// written, flushed to disk and renamed over `path`, so a reader (or a crash)
/// sees either the old file or the new one, whole.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, format!("{} is not a file path", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        {
            let mut file = File::create(&tmp)?;
            file.write_all(bytes)?;
            file.sync_all()?;
        }
        fs::rename(&tmp, path)?;
        // Make the rename itself durable where the platform allows it.
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes `files` (name, contents) as the folder `dir`, atomically: they are
/// written and flushed into a temporary sibling folder, which is then renamed
/// to `dir`, so a reader (or a crash) never sees a mix of two exports.
///
/// An existing `dir` is replaced only when it holds nothing but plain files
/// whose names `may_replace` accepts (an earlier export); anything else is
/// refused with [`io::ErrorKind::AlreadyExists`] and left untouched. Where
/// `dir` exists, the replacement takes two renames (the old folder aside, the
/// new one in place): a crash between them leaves the old export, whole,
/// beside `dir` as `.NAME.old-PID`, and never a torn one. `dir`'s parent
/// must exist: it is never made ([`io::ErrorKind::NotFound`], naming it).
pub fn write_dir_atomic(dir: &Path, files: &[(&str, &[u8])], may_replace: &dyn Fn(&str) -> bool) -> io::Result<()> {
    let name = dir.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, format!("{} is not a folder path", dir.display()))
    })?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    for (file, _) in files {
        if file.is_empty() || file.contains(['/', '\\']) || *file == "." || *file == ".." {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{file:?} is not a file name")));
        }
    }
    // The folder is made, its parent never: a typo in the path would leave
    // folders behind.
    match fs::metadata(&parent) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{} is not a folder, so {} cannot be made in it", parent.display(), dir.display()),
            ));
        }
        Err(err) if err.kind() == io::ErrorKind::NotFound => {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!(
                    "the folder {} does not exist (the export folder {} is made in it)",
                    parent.display(),
                    dir.display()
                ),
            ));
        }
        Err(err) => return Err(err),
    }
    let exists = match fs::symlink_metadata(dir) {
        Ok(meta) if meta.is_dir() => {
            check_replaceable(dir, may_replace)?;
            true
        }
        Ok(_) => {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!("{} exists and is not a folder", dir.display()),
            ));
        }
        Err(err) if err.kind() == io::ErrorKind::NotFound => false,
        Err(err) => return Err(err),
    };
    let sibling = |tag: &str| {
        let mut n = std::ffi::OsString::from(".");
        n.push(name);
        n.push(format!(".{tag}-{}", std::process::id()));
        parent.join(n)
    };
    let tmp = sibling("tmp");
    let old = sibling("old");
    let _ = fs::remove_dir_all(&tmp);
    let written = (|| {
        fs::create_dir(&tmp)?;
        for (file, bytes) in files {
            let mut f = File::create(tmp.join(file))?;
            f.write_all(bytes)?;
            f.sync_all()?;
        }
        if let Ok(d) = File::open(&tmp) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if let Err(err) = written {
        let _ = fs::remove_dir_all(&tmp);
        return Err(err);
    }
    let placed = if exists {
        let _ = fs::remove_dir_all(&old);
        fs::rename(dir, &old).and_then(|()| {
            fs::rename(&tmp, dir).inspect_err(|_| {
                // Put the old export back: nothing is lost.
                let _ = fs::rename(&old, dir);
            })
        })
    } else {
        fs::rename(&tmp, dir)
    };
    if let Err(err) = placed {
        let _ = fs::remove_dir_all(&tmp);
        return Err(err);
    }
    if let Ok(d) = File::open(&parent) {
        let _ = d.sync_all();
    }
    if exists {
        let _ = fs::remove_dir_all(&old);
    }
    Ok(())
}

/// Refuses to replace `dir` unless it holds only plain files that `may_replace` accepts.
fn check_replaceable(dir: &Path, may_replace: &dyn Fn(&str) -> bool) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let plain = entry.file_type().is_ok_and(|t| t.is_file());
        let name = entry.file_name();
        let accepted = name.to_str().is_some_and(may_replace);
        if !plain || !accepted {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} exists and holds {}, which an export would replace; choose a new folder",
                    dir.display(),
                    name.to_string_lossy()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn scratch(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("hexfleet-io-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> =
            fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        n.sort();
        n
    }

    #[test]
    fn a_folder_is_written_whole_and_an_earlier_export_replaced() {
        let root = scratch("dir");
        let out = root.join("export");
        let accept = |n: &str| std::path::Path::new(n).extension().is_some_and(|e| e == "txt");
        write_dir_atomic(&out, &[("a.txt", b"1"), ("b.txt", b"2")], &accept).unwrap();
        assert_eq!(names(&out), ["a.txt", "b.txt"]);
        // A second export with other files replaces the first one as a whole.
        write_dir_atomic(&out, &[("c.txt", b"3")], &accept).unwrap();
        assert_eq!(names(&out), ["c.txt"]);
        assert_eq!(fs::read(out.join("c.txt")).unwrap(), b"3");
        // No temporary or old folder is left behind.
        assert_eq!(names(&root), ["export"]);
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_folder_with_other_files_is_never_replaced() {
        let root = scratch("keep");
        let out = root.join("mine");
        fs::create_dir_all(&out).unwrap();
        fs::write(out.join("thesis.tex"), b"precious").unwrap();
        let err = write_dir_atomic(&out, &[("a.txt", b"1")], &|n: &str| {
            std::path::Path::new(n).extension().is_some_and(|e| e == "txt")
        })
        .unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::AlreadyExists);
        assert!(err.to_string().contains("thesis.tex"), "{err}");
        assert_eq!(names(&out), ["thesis.tex"]);
        assert_eq!(names(&root), ["mine"]);
        // A file name with a folder in it is refused before anything is written.
        let err = write_dir_atomic(&root.join("x"), &[("../a.txt", b"1")], &|_: &str| true).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert_eq!(names(&root), ["mine"]);
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_missing_parent_folder_is_named_and_never_made() {
        let root = scratch("parent");
        let out = root.join("typo").join("export");
        let err = write_dir_atomic(&out, &[("a.txt", b"1")], &|_: &str| true).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::NotFound);
        assert!(err.to_string().contains(&root.join("typo").display().to_string()), "{err}");
        assert!(names(&root).is_empty(), "folders left behind: {:?}", names(&root));
        // A file where the parent should be is refused too.
        fs::write(root.join("file"), b"x").unwrap();
        let err = write_dir_atomic(&root.join("file").join("export"), &[("a.txt", b"1")], &|_: &str| true).unwrap_err();
        assert!(err.to_string().contains("is not a folder"), "{err}");
        assert_eq!(names(&root), ["file"]);
        fs::remove_dir_all(&root).unwrap();
    }
}
