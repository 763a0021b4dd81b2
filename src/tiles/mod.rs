//! The map background: XYZ raster tiles (`{z}/{x}/{y}`, Web Mercator) under
//! the plan.
//!
//! [`TileStore`] fetches tiles off the UI thread (natively: one short-lived
//! thread per tile, at most [`MAX_IN_FLIGHT`] at once; in the browser: the
//! page's asynchronous `fetch`), decodes them (natively on that thread; in
//! the browser a few a frame), and keeps at most [`MEMORY_TILES`] decoded
//! tiles, the least recently drawn going first. A cache keeps tiles once
//! fetched, so a field visited once shows offline: natively the platform's
//! cache folder (`disk_cap` caps its size), in the browser its Cache API
//! storage (`browser_cache`). Both follow the same rules (`cache_rules`): a
//! cached tile is shown as it is; one older than [`CACHE_FRESH`] is fetched
//! again in the background for next time; past the cache's cap
//! ([`TileStore::with_cache_cap`]) the least recently used tiles go. Only
//! the tiles the map shows are asked for: no prefetch. No network is a
//! normal state: the store says so ([`TileStore::unavailable`]) and the map
//! shows a quiet notice.
//!
//! [`layer`] places the tiles in the plan's local frame and draws them.

#[cfg(target_arch = "wasm32")]
mod browser_cache;
#[cfg(any(target_arch = "wasm32", test))]
mod cache_index;
mod cache_rules;
#[cfg(not(target_arch = "wasm32"))]
mod disk_cap;
pub mod layer;

#[cfg(target_arch = "wasm32")]
pub use browser_cache::BROWSER_CACHE_CAP;
#[cfg(not(target_arch = "wasm32"))]
pub use disk_cap::DISK_CACHE_CAP;

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::sync::{Arc, mpsc};

use hexfleet_core::tiles::{TemplateError, TileKey, UrlTemplate};
use serde::{Deserialize, Serialize};
use web_time::{Duration, Instant};

/// OpenStreetMap's standard tiles.
pub const OSM_TEMPLATE: &str = "https://tile.openstreetmap.org/{z}/{x}/{y}.png";
/// The attribution OpenStreetMap's licence requires.
pub const OSM_ATTRIBUTION: &str = "© OpenStreetMap contributors";
/// The deepest zoom OpenStreetMap's standard tiles offer.
pub const OSM_MAX_ZOOM: u8 = 19;
/// Tile requests in flight at once (the tile policies ask for few).
pub const MAX_IN_FLIGHT: usize = 4;
/// Decoded tiles kept in memory (256 KiB each for 256-pixel tiles): room
/// for a full screen and a large picture at once.
pub const MEMORY_TILES: usize = 320;
/// A tile that got no answer is asked for again after this long, if still shown.
pub const RETRY_AFTER: Duration = Duration::from_secs(30);
/// A tile the server does not have (404, not an image) is asked for again after this long.
pub const MISSING_RETRY: Duration = Duration::from_mins(10);
/// How long one tile request may take before it counts as unanswered (its
/// slot is given back; a late answer is still taken).
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(10);
/// Cached tiles younger than this are used without asking the server;
/// older ones are fetched again when the network answers (and used when not).
pub const CACHE_FRESH: Duration = Duration::from_hours(720);
/// The User-Agent of tile requests (native; a browser sends its own).
pub const USER_AGENT: &str = concat!("hexfleet/", env!("CARGO_PKG_VERSION"), " (UAV area-monitoring planner)");

/// Which background the map shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum BackgroundKind {
    /// No tiles: the plain background.
    Off,
    /// OpenStreetMap's standard tiles.
    #[default]
    Map,
    /// Tiles from a URL template of the user's.
    Custom,
}

/// The map background setting (persisted).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct Background {
    /// Which background.
    pub kind: BackgroundKind,
    /// The custom source's URL template.
    pub custom_url: String,
    /// The custom source's attribution (shown on the map and in images).
    pub custom_attribution: String,
}

impl Default for Background {
    fn default() -> Background {
        Background { kind: BackgroundKind::Map, custom_url: String::new(), custom_attribution: String::new() }
    }
}

impl Background {
    /// No background.
    pub fn off() -> Background {
        Background { kind: BackgroundKind::Off, ..Background::default() }
    }

    /// Tiles from `template` with `attribution`.
    pub fn custom(template: &str, attribution: &str) -> Background {
        Background {
            kind: BackgroundKind::Custom,
            custom_url: template.to_owned(),
            custom_attribution: attribution.to_owned(),
        }
    }

    /// The tile source this setting names: `None` for no background, or why
    /// the custom template is not usable.
    pub fn source(&self) -> Result<Option<TileSource>, TemplateError> {
        match self.kind {
            BackgroundKind::Off => Ok(None),
            BackgroundKind::Map => Ok(Some(TileSource {
                template: UrlTemplate::parse(OSM_TEMPLATE)?,
                attribution: OSM_ATTRIBUTION.to_owned(),
                max_zoom: OSM_MAX_ZOOM,
            })),
            BackgroundKind::Custom => {
                let template = UrlTemplate::parse(&self.custom_url)?;
                let attribution = if self.custom_attribution.trim().is_empty() {
                    format!("Tiles: {}", host_of(template.as_str()))
                } else {
                    self.custom_attribution.trim().to_owned()
                };
                Ok(Some(TileSource { template, attribution, max_zoom: 20 }))
            }
        }
    }
}

/// The background a page address asks for with `?tiles=osm|off|TEMPLATE`
/// (the template percent-encoded), if it does and the value is usable.
///
/// ```
/// use hexfleet_app::tiles::{BackgroundKind, background_from_query};
/// let b = background_from_query("?x=1&tiles=http%3A%2F%2F127.0.0.1%3A8765%2F%7Bz%7D%2F%7Bx%7D%2F%7By%7D.png").unwrap();
/// assert_eq!((b.kind, b.custom_url.as_str()), (BackgroundKind::Custom, "http://127.0.0.1:8765/{z}/{x}/{y}.png"));
/// assert_eq!(background_from_query("?tiles=off").unwrap().kind, BackgroundKind::Off);
/// assert!(background_from_query("?tiles=nonsense").is_none());
/// ```
pub fn background_from_query(search: &str) -> Option<Background> {
    let value = search.trim_start_matches('?').split('&').find_map(|pair| pair.strip_prefix("tiles="))?;
    let value = percent_decode(value)?;
    let background = match value.as_str() {
        "osm" | "map" => Background::default(),
        "off" | "none" => Background::off(),
        url => Background::custom(url, ""),
    };
    background.source().ok().map(|_| background)
}

/// Decodes `%XX` escapes (and `+` as a space); `None` if malformed.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = text.get(i + 1..i + 3)?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// The host part of `url` (for a default attribution).
fn host_of(url: &str) -> &str {
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    rest.split('/').next().unwrap_or(rest)
}

/// Where tiles come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TileSource {
    /// The URL template.
    pub template: UrlTemplate,
    /// What the map must show while these tiles are drawn.
    pub attribution: String,
    /// The deepest zoom level the source has.
    pub max_zoom: u8,
}

/// Where a tile came from (counted for tests and the status line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// Fetched over the network.
    Network,
    /// Read from the tile cache (natively on disk; in the browser, its
    /// Cache API storage).
    Disk,
}

/// Counts of what the store did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TileStats {
    /// Tiles fetched over the network.
    pub from_network: usize,
    /// Tiles read from the tile cache (on disk, or the browser's storage).
    pub from_disk: usize,
    /// Requests that failed.
    pub failed: usize,
}

/// Why a tile did not load.
#[derive(Debug, Clone, PartialEq, Eq)]
enum FetchError {
    /// No answer: the network or the server is down (the map's notice).
    Unreachable(String),
    /// An answer, but no tile (404, not an image).
    Missing(String),
}

/// What a finished request hands back.
enum Loaded {
    /// A decoded tile.
    Image(egui::ColorImage, Origin),
    /// Bytes still to decode (in the browser, decoded on the UI thread a few a frame).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    Bytes(Vec<u8>, Origin),
}

struct Fetched {
    key: TileKey,
    /// The request's id (0 for tiles decoded in the browser).
    id: u64,
    result: Result<Loaded, FetchError>,
}

enum Entry {
    Loading {
        since: Instant,
        id: u64,
    },
    /// Bytes arrived, waiting to be decoded (browser).
    Decoding,
    Ready {
        image: Arc<egui::ColorImage>,
        used: u64,
    },
    Failed {
        at: Instant,
        retry: Duration,
    },
}

/// Tiles of one source: requests, decoded images and the caches.
pub struct TileStore {
    source: TileSource,
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    cache_dir: Option<PathBuf>,
    /// The size cap over the cache folder (the one given, all templates).
    #[cfg(not(target_arch = "wasm32"))]
    cap: Option<Arc<disk_cap::DiskCap>>,
    /// The browser tile cache's cap, bytes.
    #[cfg(target_arch = "wasm32")]
    cache_cap: u64,
    entries: HashMap<TileKey, Entry>,
    clock: u64,
    /// Requests holding one of the [`MAX_IN_FLIGHT`] slots.
    live: HashSet<u64>,
    /// Requests given up on whose threads or fetches may still run (they
    /// hold no slot, but at most as many again may pile up).
    zombies: HashSet<u64>,
    next_id: u64,
    sender: mpsc::Sender<Fetched>,
    receiver: mpsc::Receiver<Fetched>,
    wake: Arc<dyn Fn() + Send + Sync>,
    undecoded: Vec<(TileKey, Vec<u8>, Origin)>,
    unavailable: Option<String>,
    /// Times the store turned unavailable (the map's notice appears then).
    notices: usize,
    /// How long a request may go unanswered.
    timeout: Duration,
    stats: TileStats,
}

/// Tiles decoded per frame in the browser (the UI thread decodes there).
const DECODES_PER_FRAME: usize = 2;

/// Decodes a PNG or JPEG tile.
fn decode(bytes: &[u8]) -> Result<egui::ColorImage, String> {
    let image = image::load_from_memory(bytes).map_err(|e| format!("not a tile image: {e}"))?.to_rgba8();
    let size = [image.width() as usize, image.height() as usize];
    Ok(egui::ColorImage::from_rgba_unmultiplied(size, image.as_raw()))
}

/// A stable name of `template` for its disk cache folder (FNV-1a, 64 bits).
fn template_folder(template: &str) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in template.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// The platform's cache folder for tiles (`~/.cache/hexfleet/tiles` on Linux).
#[cfg(not(target_arch = "wasm32"))]
pub fn default_cache_dir() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "hexfleet").map(|d| d.cache_dir().join("tiles"))
}

/// No cache folder in the browser: tiles are kept in its Cache API storage
/// instead (see `browser_cache`).
#[cfg(target_arch = "wasm32")]
pub fn default_cache_dir() -> Option<PathBuf> {
    None
}

impl TileStore {
    /// A store for `source`, caching on disk under `cache_dir` (natively; a
    /// folder per template inside it, all of them under one cap of
    /// `DISK_CACHE_CAP`); `wake` is called from other threads when a tile
    /// arrives (ask the UI for a repaint there).
    pub fn new(source: TileSource, cache_dir: Option<PathBuf>, wake: Arc<dyn Fn() + Send + Sync>) -> TileStore {
        let (sender, receiver) = mpsc::channel();
        #[cfg(not(target_arch = "wasm32"))]
        let cap = cache_dir.clone().map(|root| Arc::new(disk_cap::DiskCap::new(root, DISK_CACHE_CAP)));
        let cache_dir = cache_dir.map(|d| d.join(template_folder(source.template.as_str())));
        TileStore {
            source,
            cache_dir,
            #[cfg(not(target_arch = "wasm32"))]
            cap,
            #[cfg(target_arch = "wasm32")]
            cache_cap: BROWSER_CACHE_CAP,
            entries: HashMap::new(),
            clock: 0,
            live: HashSet::new(),
            zombies: HashSet::new(),
            next_id: 1,
            sender,
            receiver,
            wake,
            undecoded: Vec::new(),
            unavailable: None,
            notices: 0,
            timeout: REQUEST_TIMEOUT,
            stats: TileStats::default(),
        }
    }

    /// The same store giving up on requests after `timeout` instead of
    /// [`REQUEST_TIMEOUT`] (tests).
    #[must_use]
    pub fn with_timeout(mut self, timeout: Duration) -> TileStore {
        self.timeout = timeout;
        self
    }

    /// The same store keeping its tile cache under `bytes`: natively the
    /// cache folder given to [`TileStore::new`] (all its templates
    /// together; `DISK_CACHE_CAP` unless set), in the browser its Cache
    /// API storage (`BROWSER_CACHE_CAP` unless set). Past the cap the least
    /// recently used tiles are deleted, down to nine tenths of it.
    #[must_use]
    pub fn with_cache_cap(mut self, bytes: u64) -> TileStore {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.cap = self.cap.take().map(|cap| Arc::new(disk_cap::DiskCap::new(cap.root().to_path_buf(), bytes)));
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.cache_cap = bytes;
        }
        self
    }

    /// The source.
    pub fn source(&self) -> &TileSource {
        &self.source
    }

    /// Why tiles are not coming, while the last request failed for want of
    /// an answer (cleared by the next tile that arrives).
    pub fn unavailable(&self) -> Option<&str> {
        self.unavailable.as_deref()
    }

    /// How many times tiles became unavailable (each time the notice
    /// appears; failures while it shows do not count again).
    pub fn notices(&self) -> usize {
        self.notices
    }

    /// Whether tile `key` failed and waits for its retry.
    pub fn is_failed(&self, key: TileKey) -> bool {
        matches!(self.entries.get(&key), Some(Entry::Failed { .. }))
    }

    /// What the store did so far.
    pub fn stats(&self) -> TileStats {
        self.stats
    }

    /// Requests in flight.
    pub fn in_flight(&self) -> usize {
        self.live.len()
    }

    /// When the store next has something to do by itself (a request to give
    /// up on, a failed tile to ask for again): repaint by then.
    pub fn next_deadline(&self) -> Option<Duration> {
        self.entries
            .values()
            .filter_map(|e| match e {
                Entry::Loading { since, .. } => Some(self.timeout.saturating_sub(since.elapsed())),
                Entry::Failed { at, retry } => Some(retry.saturating_sub(at.elapsed())),
                _ => None,
            })
            .min()
    }

    /// The decoded tile `key`, marking it used now.
    pub fn image(&mut self, key: TileKey) -> Option<Arc<egui::ColorImage>> {
        match self.entries.get_mut(&key) {
            Some(Entry::Ready { image, used }) => {
                *used = self.clock;
                Some(Arc::clone(image))
            }
            _ => None,
        }
    }

    /// Whether tile `key` is decoded and held.
    pub fn is_ready(&self, key: TileKey) -> bool {
        matches!(self.entries.get(&key), Some(Entry::Ready { .. }))
    }

    /// Whether tile `key` has an answer (a tile, or a failure) rather than
    /// none yet.
    pub fn is_settled(&self, key: TileKey) -> bool {
        matches!(self.entries.get(&key), Some(Entry::Ready { .. } | Entry::Failed { .. }))
    }

    /// Starts a new frame: takes what arrived, gives up on requests past
    /// [`REQUEST_TIMEOUT`] and decodes (in the browser) a few tiles.
    /// Returns whether anything new is ready.
    pub fn poll(&mut self) -> bool {
        self.clock += 1;
        let mut changed = false;
        while let Ok(fetched) = self.receiver.try_recv() {
            changed |= self.arrived(fetched);
        }
        for _ in 0..DECODES_PER_FRAME.min(self.undecoded.len()) {
            let (key, bytes, origin) = self.undecoded.remove(0);
            let result = decode(&bytes).map(|i| Loaded::Image(i, origin)).map_err(FetchError::Missing);
            changed |= self.take(Fetched { key, id: 0, result });
        }
        self.expire_requests();
        if !self.undecoded.is_empty() {
            // More to decode: the next frame must come even if nothing else asks for it.
            (self.wake)();
        }
        changed
    }

    /// An answer: frees its slot and is taken. A late answer (its request
    /// was given up on) is taken only if it brings a tile none is held or
    /// coming for; a late failure is dropped.
    fn arrived(&mut self, fetched: Fetched) -> bool {
        self.live.remove(&fetched.id);
        self.zombies.remove(&fetched.id);
        let current = matches!(self.entries.get(&fetched.key), Some(Entry::Loading { id, .. }) if *id == fetched.id);
        let welcome = fetched.result.is_ok()
            && !matches!(
                self.entries.get(&fetched.key),
                Some(Entry::Ready { .. } | Entry::Loading { .. } | Entry::Decoding)
            );
        if current || welcome { self.take(fetched) } else { false }
    }

    /// Requests without an answer for too long count as unanswered.
    fn expire_requests(&mut self) {
        let late: Vec<(TileKey, u64)> = self
            .entries
            .iter()
            .filter_map(|(k, e)| match e {
                Entry::Loading { since, id } if since.elapsed() > self.timeout => Some((*k, *id)),
                _ => None,
            })
            .collect();
        for (key, id) in late {
            self.live.remove(&id);
            self.zombies.insert(id);
            let why = format!("no answer within {:.1} s", self.timeout.as_secs_f64());
            self.take(Fetched { key, id, result: Err(FetchError::Unreachable(why)) });
        }
    }

    fn take(&mut self, fetched: Fetched) -> bool {
        match fetched.result {
            Ok(Loaded::Image(image, origin)) => {
                match origin {
                    Origin::Network => {
                        self.stats.from_network += 1;
                        self.unavailable = None;
                    }
                    Origin::Disk => self.stats.from_disk += 1,
                }
                self.entries.insert(fetched.key, Entry::Ready { image: Arc::new(image), used: self.clock });
                true
            }
            Ok(Loaded::Bytes(bytes, origin)) => {
                self.entries.insert(fetched.key, Entry::Decoding);
                self.undecoded.push((fetched.key, bytes, origin));
                false
            }
            Err(err) => {
                self.stats.failed += 1;
                let retry = match &err {
                    FetchError::Unreachable(why) => {
                        if self.unavailable.is_none() {
                            self.notices += 1;
                            log::info!("map tiles unavailable: {why}");
                        }
                        self.unavailable = Some(why.clone());
                        RETRY_AFTER
                    }
                    FetchError::Missing(_) => MISSING_RETRY,
                };
                self.entries.insert(fetched.key, Entry::Failed { at: Instant::now(), retry });
                false
            }
        }
    }

    /// Drops the least recently drawn tiles beyond [`MEMORY_TILES`] (never
    /// one asked for this frame).
    fn evict(&mut self) {
        let ready = self.entries.values().filter(|e| matches!(e, Entry::Ready { .. })).count();
        if ready <= MEMORY_TILES {
            return;
        }
        let mut by_use: Vec<(u64, TileKey)> = self
            .entries
            .iter()
            .filter_map(|(k, e)| match e {
                Entry::Ready { used, .. } if *used < self.clock => Some((*used, *k)),
                _ => None,
            })
            .collect();
        by_use.sort_unstable();
        for (_, key) in by_use.into_iter().take(ready - MEMORY_TILES) {
            self.entries.remove(&key);
        }
    }

    /// Asks for `keys` (most wanted first) that are not held, as long as
    /// fewer than [`MAX_IN_FLIGHT`] requests are out; marks held ones used
    /// this frame.
    pub fn request(&mut self, keys: &[TileKey]) {
        // Failures whose retry time has come are forgotten, so asked for again.
        self.entries.retain(|_, e| !matches!(e, Entry::Failed { at, retry } if at.elapsed() >= *retry));
        for &key in keys {
            let free = self.live.len() < MAX_IN_FLIGHT && self.live.len() + self.zombies.len() < 2 * MAX_IN_FLIGHT;
            match self.entries.get_mut(&key) {
                Some(Entry::Ready { used, .. }) => *used = self.clock,
                None if free => {
                    let id = self.next_id;
                    self.next_id += 1;
                    self.live.insert(id);
                    self.entries.insert(key, Entry::Loading { since: Instant::now(), id });
                    self.start(key, id);
                }
                // Loading, decoding, failed (until its retry), or no slot free.
                _ => {}
            }
        }
        self.evict();
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn cache_path(&self, key: TileKey) -> Option<PathBuf> {
        self.cache_dir
            .as_ref()
            .map(|d| d.join(key.z.to_string()).join(key.x.to_string()).join(format!("{}.tile", key.y)))
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn start(&mut self, key: TileKey, id: u64) {
        let url = self.source.template.url(key);
        let path = self.cache_path(key);
        let cap = self.cap.clone();
        let sender = self.sender.clone();
        let wake = Arc::clone(&self.wake);
        let timeout = self.timeout;
        let spawned = std::thread::Builder::new().name("hexfleet tile".into()).spawn(move || {
            let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                load_native(&url, path.as_deref(), cap.as_deref(), timeout)
            }));
            let (result, refresh) =
                loaded.unwrap_or_else(|_| (Err(FetchError::Unreachable("the tile thread failed".into())), false));
            drop(sender.send(Fetched { key, id, result }));
            wake();
            // An old cached copy was shown; fetch a fresh one for next time.
            if refresh && let (Ok((bytes, _)), Some(path)) = (fetch_native(&url, timeout), &path) {
                write_cache(path, &bytes, cap.as_deref());
            }
            // With the tile handed over: keep the folder under its cap.
            if let Some(cap) = &cap {
                cap.enforce();
            }
        });
        if let Err(err) = spawned {
            let result = Err(FetchError::Unreachable(format!("no thread: {err}")));
            drop(self.sender.send(Fetched { key, id, result }));
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn start(&mut self, key: TileKey, id: u64) {
        let url = self.source.template.url(key);
        let sender = self.sender.clone();
        let wake = Arc::clone(&self.wake);
        browser_cache::load(url, self.cache_cap, move |result| {
            drop(sender.send(Fetched { key, id, result }));
            wake();
        });
    }

    /// Natively: waits until every one of `keys` has an answer, or until
    /// `timeout` passes, asking for them as slots free up (for pictures
    /// rendered without a window). Returns whether all of them are settled.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait_for(&mut self, keys: &[TileKey], timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            self.poll();
            self.request(keys);
            if keys.iter().all(|&k| self.is_settled(k)) {
                return true;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            if let Ok(fetched) = self.receiver.recv_timeout(left.min(Duration::from_millis(50))) {
                self.arrived(fetched);
            }
        }
    }
}

/// Natively: the tile from the disk cache (marked used there), or else from
/// the network (then written to the cache atomically, counted by `cap`). A
/// cached tile older than [`CACHE_FRESH`] (by its modification time: when
/// it was fetched) is returned as it is, with `true`: fetch a fresh one for
/// the cache afterwards.
#[cfg(not(target_arch = "wasm32"))]
fn load_native(
    url: &str,
    cache: Option<&std::path::Path>,
    cap: Option<&disk_cap::DiskCap>,
    timeout: Duration,
) -> (Result<Loaded, FetchError>, bool) {
    if let Some(path) = cache
        && let Ok(bytes) = std::fs::read(path)
        && let Ok(image) = decode(&bytes)
    {
        let age = std::fs::metadata(path).and_then(|m| m.modified()).ok().and_then(|t| t.elapsed().ok());
        disk_cap::mark_used(path);
        return (Ok(Loaded::Image(image, Origin::Disk)), cache_rules::is_stale(age));
    }
    let result = fetch_native(url, timeout).map(|(bytes, image)| {
        if let Some(path) = cache {
            write_cache(path, &bytes, cap);
        }
        Loaded::Image(image, Origin::Network)
    });
    (result, false)
}

/// Natively: writes a fetched tile to the disk cache, atomically, and tells
/// `cap` (which trims the folder later, in [`disk_cap::DiskCap::enforce`]).
#[cfg(not(target_arch = "wasm32"))]
fn write_cache(path: &std::path::Path, bytes: &[u8], cap: Option<&disk_cap::DiskCap>) {
    let replaced = std::fs::metadata(path).map_or(0, |m| m.len());
    let written = path
        .parent()
        .map_or(Ok(()), std::fs::create_dir_all)
        .and_then(|()| hexfleet_core::io::write_atomic(path, bytes));
    match written {
        Ok(()) => {
            if let Some(cap) = cap {
                cap.wrote(bytes.len() as u64, replaced);
            }
        }
        Err(err) => log::warn!("tile cache {}: {err}", path.display()),
    }
}

/// Largest tile accepted, bytes.
#[cfg(not(target_arch = "wasm32"))]
const MAX_TILE_BYTES: u64 = 8 << 20;

/// Natively: one tile from the network, its bytes and the decoded image; the
/// whole exchange (name lookup, connection, answer) within `timeout`.
#[cfg(not(target_arch = "wasm32"))]
fn fetch_native(url: &str, timeout: Duration) -> Result<(Vec<u8>, egui::ColorImage), FetchError> {
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .timeout_global(Some(timeout))
        .http_status_as_error(false)
        .user_agent(USER_AGENT)
        .build()
        .into();
    let mut response = agent.get(url).call().map_err(|e| FetchError::Unreachable(e.to_string()))?;
    let status = response.status();
    if !status.is_success() {
        return Err(status_error(status.as_u16(), status.canonical_reason().unwrap_or("")));
    }
    let bytes = response
        .body_mut()
        .with_config()
        .limit(MAX_TILE_BYTES)
        .read_to_vec()
        .map_err(|e| FetchError::Unreachable(e.to_string()))?;
    let image = decode(&bytes).map_err(FetchError::Missing)?;
    Ok((bytes, image))
}

/// An HTTP error status as a failure: refusals (403, 429) and server errors
/// mean no tiles for now; anything else, no such tile.
fn status_error(status: u16, text: &str) -> FetchError {
    let why = format!("HTTP {status} {text}");
    if status == 403 || status == 429 || status >= 500 {
        FetchError::Unreachable(why)
    } else {
        FetchError::Missing(why)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn backgrounds_name_their_sources_and_bad_templates() {
        assert_eq!(Background::off().source().unwrap(), None);
        let osm = Background::default().source().unwrap().unwrap();
        assert_eq!(osm.attribution, OSM_ATTRIBUTION);
        assert_eq!(osm.template.url(TileKey { z: 2, x: 1, y: 3 }), "https://tile.openstreetmap.org/2/1/3.png");
        let custom = Background::custom("http://127.0.0.1:9/t/{z}/{x}/{y}.png", "").source().unwrap().unwrap();
        assert_eq!(custom.attribution, "Tiles: 127.0.0.1:9");
        let err = Background::custom("http://127.0.0.1:9/{z}.png", "").source().unwrap_err();
        assert!(err.0.contains("{x} and {y}"), "{err}");
    }

    #[test]
    fn cache_folders_differ_per_template_and_stay_the_same() {
        assert_eq!(template_folder(OSM_TEMPLATE), template_folder(OSM_TEMPLATE));
        assert_ne!(template_folder(OSM_TEMPLATE), template_folder("http://127.0.0.1/{z}/{x}/{y}.png"));
    }
}
