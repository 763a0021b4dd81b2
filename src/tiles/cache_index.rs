//! The browser tile cache's index: each cached tile's size and last use,
//! by URL, so the cache knows its total size and which tiles to drop first
//! once it outgrows its cap (the Cache API itself tells neither without
//! reading every entry).
//!
//! Plain data with a JSON form, platform-independent so it is tested
//! natively; `browser_cache` keeps one in memory and stores it beside the
//! tiles.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::cache_rules::{self, CachedTile};

/// What the index knows of one tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Known {
    /// Its size, bytes.
    bytes: u64,
    /// When it was last read or written, milliseconds since the Unix epoch.
    used_ms: u64,
}

/// The cached tiles by URL: size and last use.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct TileIndex {
    tiles: HashMap<String, Known>,
}

impl TileIndex {
    /// The index stored as `text`; an empty one (logged) if `text` is not
    /// an index (then the cache's entries are found again one by one).
    pub fn from_json(text: &str) -> TileIndex {
        serde_json::from_str(text).unwrap_or_else(|err| {
            log::warn!("tile cache index unreadable, starting a new one: {err}");
            TileIndex::default()
        })
    }

    /// The index as JSON (`None`, logged, if it cannot be written).
    pub fn to_json(&self) -> Option<String> {
        serde_json::to_string(self).map_err(|err| log::warn!("tile cache index not written: {err}")).ok()
    }

    /// How many tiles it knows.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn len(&self) -> usize {
        self.tiles.len()
    }

    /// Whether it knows no tile.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn is_empty(&self) -> bool {
        self.tiles.is_empty()
    }

    /// Whether it knows the tile at `url`.
    pub fn contains(&self, url: &str) -> bool {
        self.tiles.contains_key(url)
    }

    /// The cached tiles' total size, bytes.
    pub fn total_bytes(&self) -> u64 {
        self.tiles.values().fold(0u64, |sum, k| sum.saturating_add(k.bytes))
    }

    /// The tile at `url`, of `bytes`, was read or written at `now_ms`.
    pub fn used(&mut self, url: &str, bytes: u64, now_ms: u64) {
        let known = Known { bytes, used_ms: now_ms };
        match self.tiles.get_mut(url) {
            // Never back in time (another tab's clock, a clock set back).
            Some(k) => *k = Known { used_ms: k.used_ms.max(now_ms), ..known },
            None => {
                self.tiles.insert(url.to_owned(), known);
            }
        }
    }

    /// The tile at `url` is no longer cached.
    pub fn forget(&mut self, url: &str) {
        self.tiles.remove(url);
    }

    /// The URLs to delete so the cache fits `cap` bytes again (see
    /// [`cache_rules::least_recently_used`]), least recently used first;
    /// they are forgotten here at once.
    pub fn take_evictions(&mut self, cap: u64) -> Vec<String> {
        if self.total_bytes() <= cap {
            return Vec::new();
        }
        let tiles = self.tiles.iter().map(|(url, k)| CachedTile { key: url.clone(), bytes: k.bytes, used: k.used_ms });
        let evict: Vec<String> =
            cache_rules::least_recently_used(tiles.collect(), cap).into_iter().map(|t| t.key).collect();
        for url in &evict {
            self.tiles.remove(url);
        }
        evict
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAP: u64 = 1_000;

    /// Five 300-byte tiles used at 10, 20, …, 50 ms, named against that order.
    fn five() -> TileIndex {
        let mut index = TileIndex::default();
        for (i, url) in ["https://t/e", "https://t/d", "https://t/c", "https://t/b", "https://t/a"].iter().enumerate() {
            index.used(url, 300, 10 * (i as u64 + 1));
        }
        index
    }

    #[test]
    fn the_index_counts_sizes_and_takes_the_least_recently_used() {
        let mut index = five();
        assert_eq!(index.total_bytes(), 1_500);
        // "e" was first used longest ago, but is used again now.
        index.used("https://t/e", 300, 60);
        let evicted = index.take_evictions(CAP);
        assert_eq!(evicted, ["https://t/d", "https://t/c"]);
        assert_eq!(index.len(), 3);
        assert!(index.contains("https://t/e") && index.contains("https://t/a") && !index.contains("https://t/d"));
        assert!(index.total_bytes() <= cache_rules::trim_target(CAP));
        assert!(index.take_evictions(CAP).is_empty(), "it fits now");
    }

    #[test]
    fn a_rewritten_tile_takes_its_new_size_and_use_never_goes_back() {
        let mut index = five();
        // "a" rewritten smaller, stamped 5 ms after a use at 50 ms: it
        // still counts as used at 50 (else it would go first below).
        index.used("https://t/a", 100, 5);
        assert_eq!(index.total_bytes(), 1_300);
        index.used("https://t/b", 300, 70);
        assert_eq!(index.take_evictions(1_100), ["https://t/e", "https://t/d"]);
        index.forget("https://t/a");
        assert!(!index.contains("https://t/a"));
        assert_eq!(index.total_bytes(), 600);
    }

    #[test]
    fn the_index_survives_its_json_and_garbage_gives_an_empty_one() {
        let index = five();
        let json = index.to_json().unwrap_or_default();
        assert!(json.contains("\"https://t/a\""), "{json}");
        assert_eq!(TileIndex::from_json(&json), index);
        assert!(TileIndex::from_json("not json").is_empty());
        assert!(TileIndex::from_json("{\"https://t/a\": 3}").is_empty());
    }
}
