//! A size cap for the desktop tile cache folder, with least-recently-used
//! eviction.
//!
//! The folder holds `<template folder>/<z>/<x>/<y>.tile` (see
//! `TileStore::cache_path`), the template folder named by 16 hex digits.
//! A tile file's modification time is when it was fetched (the 30-day rule,
//! [`super::cache_rules::is_stale`], reads it), so "last used" cannot live
//! there too: a tile shown every day would never turn stale. A hit instead
//! sets the file's access time ([`mark_used`]), and a tile's last use is the
//! later of its access and modification times (a write is a use).
//!
//! [`DiskCap`] keeps a running total in memory: the folder is walked once at
//! the first write, written sizes are added after that, and the folder is
//! walked again only when the total passes the cap, to delete the least
//! recently used tiles down to nine tenths of it. Only files that have the
//! shape of the cache's own tiles are ever counted or deleted.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::SystemTime;

use super::cache_rules::{self, CachedTile};

/// The desktop tile cache's default cap, bytes (512 MiB: some 25 000
/// street-map tiles, many fields' worth). Change it with
/// `TileStore::with_cache_cap`.
pub const DISK_CACHE_CAP: u64 = 512 << 20;

/// The file name ending of a cached tile.
const TILE_SUFFIX: &str = ".tile";

/// The cap over one cache folder, shared by a store and its tile threads.
#[derive(Debug)]
pub struct DiskCap {
    root: PathBuf,
    cap: u64,
    state: Mutex<Tally>,
}

/// What the cap knows of the folder.
#[derive(Debug, Default)]
struct Tally {
    /// The tiles' total size, bytes, once walked.
    total: Option<u64>,
    /// A tile was written since the store started (the first walk waits for one).
    written: bool,
    /// A walk (and maybe a trim) is under way on some thread.
    walking: bool,
    /// Bytes written while walking (the walk may not have seen them).
    written_while_walking: u64,
}

impl DiskCap {
    /// A cap of `cap` bytes over the tiles under `root` (the folder holding
    /// one folder per template).
    pub fn new(root: PathBuf, cap: u64) -> DiskCap {
        DiskCap { root, cap, state: Mutex::new(Tally::default()) }
    }

    /// The folder the cap covers.
    pub fn root(&self) -> &Path {
        &self.root
    }

    fn tally(&self) -> MutexGuard<'_, Tally> {
        // A thread that panicked holding the lock left plain numbers behind.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A tile file of `bytes` was written, replacing one of `replaced`
    /// bytes (0 for a new tile). Cheap: call [`DiskCap::enforce`] after.
    pub fn wrote(&self, bytes: u64, replaced: u64) {
        let mut tally = self.tally();
        tally.written = true;
        if let Some(total) = &mut tally.total {
            *total = total.saturating_add(bytes).saturating_sub(replaced);
        }
        if tally.walking {
            tally.written_while_walking = tally.written_while_walking.saturating_add(bytes);
        }
    }

    /// After a write: learns the folder's size (the first time) and, when
    /// over the cap, deletes the least recently used tiles down to nine
    /// tenths of it. Walks the folder, so call it off the UI thread, after
    /// the tile is handed over. Does nothing before the first write, while
    /// under the cap, or while another thread walks.
    pub fn enforce(&self) {
        {
            let mut tally = self.tally();
            let fits = tally.total.is_some_and(|total| total <= self.cap);
            if !tally.written || tally.walking || fits {
                return;
            }
            tally.walking = true;
            tally.written_while_walking = 0;
        }
        let tiles = tile_files(&self.root);
        let found = tiles.iter().fold(0u64, |sum, t| sum.saturating_add(t.bytes));
        let mut freed = 0u64;
        let evicted = cache_rules::least_recently_used(tiles, self.cap);
        let count = evicted.len();
        for tile in evicted {
            match fs::remove_file(&tile.key) {
                Err(err) if err.kind() != std::io::ErrorKind::NotFound => {
                    log::warn!("tile cache: {} not deleted: {err}", tile.key.display());
                }
                // Deleted, or gone already (another store trimmed it).
                _ => freed += tile.bytes,
            }
        }
        if count > 0 {
            log::info!("tile cache over {} MiB: {count} least recently used tiles deleted", self.cap >> 20);
        }
        let mut tally = self.tally();
        tally.total = Some(found.saturating_sub(freed).saturating_add(tally.written_while_walking));
        tally.walking = false;
    }
}

/// Marks the cached tile at `path` used now (its access time; see the
/// module's notes). Failures are logged quietly: the tile still shows, it
/// only looks older to eviction.
pub fn mark_used(path: &Path) {
    let now = SystemTime::now();
    // Windows sets times only through a handle opened for writing; elsewhere
    // the owner may set them through any (and a write handle would tell
    // file watchers of a write on closing).
    let marked = fs::File::options()
        .read(true)
        .write(cfg!(windows))
        .open(path)
        .and_then(|file| file.set_times(fs::FileTimes::new().set_accessed(now)));
    if let Err(err) = marked {
        log::debug!("tile cache: {} not marked used: {err}", path.display());
    }
}

/// When the tile file of `meta` was last used: the later of its access and
/// modification times (either may be missing on some systems).
fn last_use(meta: &fs::Metadata) -> SystemTime {
    let modified = meta.modified().ok();
    let accessed = meta.accessed().ok();
    modified.max(accessed).unwrap_or(SystemTime::UNIX_EPOCH)
}

/// Whether `name` is all ASCII digits (a zoom level, a column, a row).
fn is_number(name: &str) -> bool {
    !name.is_empty() && name.bytes().all(|b| b.is_ascii_digit())
}

/// Whether `name` names a template folder (16 lowercase hex digits).
fn is_template_folder(name: &str) -> bool {
    name.len() == 16 && name.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// Whether `name` names a tile file (`<row>.tile`; a temporary file of an
/// unfinished write starts with a dot and is left alone).
fn is_tile_file(name: &str) -> bool {
    name.strip_suffix(TILE_SUFFIX).is_some_and(is_number)
}

/// The subfolders of `dir` whose names pass `keep` (symbolic links are not
/// followed). An unreadable folder counts as empty, logged.
fn folders(dir: &Path, keep: fn(&str) -> bool) -> Vec<PathBuf> {
    entries(dir)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .filter(|e| e.file_name().to_str().is_some_and(keep))
        .map(|e| e.path())
        .collect()
}

/// The entries of `dir`; none (logged) if it cannot be read.
fn entries(dir: &Path) -> impl Iterator<Item = fs::DirEntry> {
    let read = fs::read_dir(dir).map_err(|err| {
        if err.kind() != std::io::ErrorKind::NotFound {
            log::warn!("tile cache: {} not read: {err}", dir.display());
        }
    });
    read.into_iter().flatten().filter_map(Result::ok)
}

/// The cache's tile files under `root`, with sizes and last uses: only
/// regular files at `<16 hex digits>/<z>/<x>/<y>.tile`.
fn tile_files(root: &Path) -> Vec<CachedTile<PathBuf, SystemTime>> {
    let mut tiles = Vec::new();
    for template in folders(root, is_template_folder) {
        for z in folders(&template, is_number) {
            for x in folders(&z, is_number) {
                for entry in entries(&x) {
                    if !entry.file_name().to_str().is_some_and(is_tile_file) {
                        continue;
                    }
                    // `DirEntry::metadata` does not follow a symbolic link.
                    if let Ok(meta) = entry.metadata()
                        && meta.is_file()
                    {
                        tiles.push(CachedTile { key: entry.path(), bytes: meta.len(), used: last_use(&meta) });
                    }
                }
            }
        }
    }
    tiles
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use std::time::Duration;

    use super::*;

    /// A fresh folder under the system's temporary one, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> TempDir {
            let nanos = SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).unwrap().as_nanos();
            let dir = std::env::temp_dir().join(format!("hexfleet-disk-cap-{name}-{}-{nanos}", std::process::id()));
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            drop(fs::remove_dir_all(&self.0));
        }
    }

    const TEMPLATE: &str = "0123456789abcdef";

    /// Writes `bytes` bytes at `rel` under `root`, last used (and modified)
    /// `days_ago` days ago.
    fn put(root: &Path, rel: &str, bytes: usize, days_ago: u64) -> PathBuf {
        let path = root.join(rel);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, vec![7u8; bytes]).unwrap();
        let at = SystemTime::now() - Duration::from_hours(24 * days_ago);
        let file = fs::File::options().write(true).open(&path).unwrap();
        file.set_times(fs::FileTimes::new().set_accessed(at).set_modified(at)).unwrap();
        path
    }

    fn tile(root: &Path, y: u32, bytes: usize, days_ago: u64) -> PathBuf {
        put(root, &format!("{TEMPLATE}/12/34/{y}.tile"), bytes, days_ago)
    }

    #[test]
    fn the_least_recently_used_tiles_go_and_a_touched_one_stays() {
        let dir = TempDir::new("lru");
        let root = &dir.0;
        // Ten 100-byte tiles; the higher the row, the older the tile, so
        // name order and use order disagree.
        let tiles: Vec<PathBuf> = (0..10).map(|y| tile(root, y, 100, 10 + u64::from(y))).collect();
        // The oldest but one is shown again: used now.
        let modified = fs::metadata(&tiles[8]).unwrap().modified().unwrap();
        mark_used(&tiles[8]);
        // Files the cache did not write, older than every tile.
        let strangers = [
            put(root, "notes.txt", 5_000, 90),
            put(root, &format!("{TEMPLATE}/12/34/.3.tile.tmp-99"), 5_000, 90),
            put(root, &format!("{TEMPLATE}/12/34/3.png"), 5_000, 90),
            put(root, "not-a-template/12/34/1.tile", 5_000, 90),
            put(root, &format!("{TEMPLATE}/z12/34/1.tile"), 5_000, 90),
        ];

        // 1 000 bytes of tiles under a cap of 750: down to 675, so four go.
        let cap = DiskCap::new(root.clone(), 750);
        cap.wrote(100, 0);
        cap.enforce();

        let kept: Vec<bool> = tiles.iter().map(|t| t.exists()).collect();
        let expect = [true, true, true, true, true, false, false, false, true, false];
        assert_eq!(kept, expect, "rows 9, 7, 6 and 5 are the least recently used (8 was touched)");
        assert!(strangers.iter().all(|s| s.exists()), "a file the cache did not write was deleted");
        assert_eq!(fs::metadata(&tiles[8]).unwrap().modified().unwrap(), modified, "use must not reset the fetch time");
        let left: u64 = tile_files(root).iter().map(|t| t.bytes).sum();
        assert!(left <= cache_rules::trim_target(750), "{left} bytes left");
        assert_eq!(cap.tally().total, Some(left));
    }

    #[test]
    fn the_total_is_learnt_at_the_first_write_and_trimmed_only_past_the_cap() {
        let dir = TempDir::new("tally");
        let root = &dir.0;
        // 500 bytes, row 0 the oldest.
        let old: Vec<PathBuf> = (0..5).map(|y| tile(root, y, 100, u64::from(5 - y))).collect();
        let cap = DiskCap::new(root.clone(), 800);
        cap.enforce();
        assert_eq!(cap.tally().total, None, "no walk before the first write");

        tile(root, 5, 100, 0);
        cap.wrote(100, 0);
        cap.enforce();
        assert_eq!(cap.tally().total, Some(600), "the first write walks the folder");
        for y in 6..8 {
            tile(root, y, 100, 0);
            cap.wrote(100, 0);
            cap.enforce();
        }
        assert_eq!(cap.tally().total, Some(800));
        assert_eq!(tile_files(root).len(), 8, "at the cap, nothing goes");

        // Past the cap: down to 720 at most, the two oldest going.
        tile(root, 8, 100, 0);
        cap.wrote(100, 0);
        cap.enforce();
        let kept: Vec<bool> = old.iter().map(|t| t.exists()).collect();
        assert_eq!(kept, [false, false, true, true, true]);
        assert_eq!(cap.tally().total, Some(700));

        // A tile rewritten smaller counts only the difference.
        cap.wrote(40, 100);
        assert_eq!(cap.tally().total, Some(640));
    }
}
