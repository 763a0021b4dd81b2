//! The rules both tile caches follow (the desktop's cache folder and the
//! browser's Cache API storage): when a cached tile is old enough to be
//! fetched again, and which tiles go first once a cache outgrows its cap.
//!
//! Plain functions over plain values, the same on every platform, so the
//! desktop and the browser cannot drift apart and both are tested natively.

use std::time::Duration;

use super::CACHE_FRESH;

/// Whether a cached tile of age `age` is stale: it is still shown, and a
/// fresh copy is fetched for next time. A tile of unknown age (its time
/// unreadable, or later than now) counts as fresh.
pub fn is_stale(age: Option<Duration>) -> bool {
    age.is_some_and(|age| age >= CACHE_FRESH)
}

/// The age at `now_ms` of something made at `then_ms` (both milliseconds
/// since the Unix epoch); `None` when `then_ms` lies after `now_ms` (a
/// clock set back), like `SystemTime::elapsed` failing natively.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub fn age_from_millis(then_ms: u64, now_ms: u64) -> Option<Duration> {
    now_ms.checked_sub(then_ms).map(Duration::from_millis)
}

/// Whether `bytes` start like a tile the store can decode (PNG or JPEG):
/// only such answers go into a cache, as natively only decoded tiles do.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub fn looks_like_tile(bytes: &[u8]) -> bool {
    matches!(image::guess_format(bytes), Ok(image::ImageFormat::Png | image::ImageFormat::Jpeg))
}

/// What a cache keeps once it outgrows `cap` bytes: nine tenths of the cap,
/// so that trimming does not run again at the very next write.
pub fn trim_target(cap: u64) -> u64 {
    cap - cap / 10
}

/// One cached tile as eviction sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CachedTile<K, T> {
    /// What names the tile in its cache (a path, a URL).
    pub key: K,
    /// Its size, bytes.
    pub bytes: u64,
    /// When it was last used (read or written); older goes first.
    pub used: T,
}

/// The tiles to delete from a cache holding `tiles` under `cap` bytes: none
/// while they fit; else the least recently used ones, oldest first, until
/// the rest fit in [`trim_target`]`(cap)`. Tiles used at the same time go
/// in the order given.
pub fn least_recently_used<K, T: Ord>(mut tiles: Vec<CachedTile<K, T>>, cap: u64) -> Vec<CachedTile<K, T>> {
    let mut left = tiles.iter().fold(0u64, |sum, t| sum.saturating_add(t.bytes));
    if left <= cap {
        return Vec::new();
    }
    let target = trim_target(cap);
    // Stable: ties keep their order.
    tiles.sort_by(|a, b| a.used.cmp(&b.used));
    let mut evict = Vec::new();
    for tile in tiles {
        if left <= target {
            break;
        }
        left = left.saturating_sub(tile.bytes);
        evict.push(tile);
    }
    evict
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tile(key: &str, bytes: u64, used: u64) -> CachedTile<String, u64> {
        CachedTile { key: key.to_owned(), bytes, used }
    }

    fn keys(tiles: &[CachedTile<String, u64>]) -> Vec<&str> {
        tiles.iter().map(|t| t.key.as_str()).collect()
    }

    #[test]
    fn tiles_turn_stale_at_thirty_days_and_unknown_ages_stay_fresh() {
        let day = Duration::from_hours(24);
        assert!(!is_stale(None));
        assert!(!is_stale(Some(Duration::ZERO)));
        assert!(!is_stale(Some(29 * day + Duration::from_secs(86_399))));
        assert!(is_stale(Some(30 * day)));
        assert!(is_stale(Some(400 * day)));
    }

    #[test]
    fn ages_in_milliseconds_refuse_times_after_now() {
        assert_eq!(age_from_millis(1_000, 61_000), Some(Duration::from_mins(1)));
        assert_eq!(age_from_millis(5_000, 5_000), Some(Duration::ZERO));
        assert_eq!(age_from_millis(5_001, 5_000), None);
    }

    #[test]
    fn only_png_and_jpeg_look_like_tiles() {
        assert!(looks_like_tile(b"\x89PNG\r\n\x1a\n rest"));
        assert!(looks_like_tile(&[0xff, 0xd8, 0xff, 0xe0, 0, 0]));
        assert!(!looks_like_tile(b"<html>rate limited</html>"));
        assert!(!looks_like_tile(b""));
        assert!(!looks_like_tile(b"GIF89a...."));
    }

    #[test]
    fn nothing_goes_while_the_tiles_fit() {
        let tiles = vec![tile("a", 40, 1), tile("b", 60, 2)];
        assert!(least_recently_used(tiles, 100).is_empty());
    }

    #[test]
    fn the_least_recently_used_go_first_down_to_nine_tenths() {
        // Names and insertion order both disagree with the use order.
        let tiles = vec![tile("a", 30, 50), tile("b", 30, 10), tile("c", 30, 40), tile("d", 30, 20), tile("e", 30, 30)];
        // 150 bytes under a cap of 100: down to 90 at most, so 60 bytes go.
        let evicted = least_recently_used(tiles, 100);
        assert_eq!(keys(&evicted), ["b", "d"]);
        let freed: u64 = evicted.iter().map(|t| t.bytes).sum();
        assert!(150 - freed <= trim_target(100));
    }

    #[test]
    fn trimming_goes_below_the_cap_not_just_to_it() {
        // 110 bytes under a cap of 100: freeing 10 would fit the cap, but
        // trimming goes on to 90 so the next write does not trim again.
        let tiles = (0..11).map(|i| tile(&format!("t{i:02}"), 10, 100 - i)).collect();
        let evicted = least_recently_used(tiles, 100);
        assert_eq!(keys(&evicted), ["t10", "t09"]);
        assert_eq!(trim_target(100), 90);
        assert_eq!(trim_target(0), 0);
    }

    #[test]
    fn ties_keep_their_order_and_one_huge_tile_empties_the_cache() {
        let tiles = vec![tile("x", 10, 5), tile("y", 10, 5), tile("z", 10, 5)];
        assert_eq!(keys(&least_recently_used(tiles, 15)), ["x", "y"]);
        let huge = vec![tile("big", 1_000, 2), tile("small", 5, 1)];
        assert_eq!(keys(&least_recently_used(huge, 100)), ["small", "big"]);
    }
}
