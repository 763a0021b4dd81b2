//! The browser's tile cache: tiles kept in the page's Cache API storage
//! (`caches.open("hexfleet-tiles-v1")`), so a field visited once shows
//! offline, by the desktop cache's rules (`cache_rules`).
//!
//! Each tile is a `Response` under its own URL holding its bytes, with the
//! header `x-hexfleet-fetched`: when it was fetched (milliseconds since the
//! Unix epoch). A cached tile is always shown; one older than
//! [`super::CACHE_FRESH`] is fetched again in the background and, when that
//! works, replaced for next time. A tile not cached is fetched, shown and
//! put into the cache (only answers that look like PNG or JPEG tiles).
//!
//! The Cache API tells neither sizes nor last uses without reading every
//! entry, so a small index ([`TileIndex`]: URL → bytes, last use) is kept in
//! memory and stored as JSON in the same cache under [`INDEX_URL`], a few
//! seconds after it changes. The same cache rather than `localStorage`:
//! the index is cleared and evicted together with the tiles it describes
//! (a browser drops an origin's storage as a whole), it is not bound by
//! `localStorage`'s few megabytes, and writing it does not block the page.
//! Entries the index missed (the page closed before it was stored, another
//! tab's index stored over it) are found again when the page starts. Past
//! the cap the least recently used tiles are deleted, down to nine tenths.
//!
//! Where the Cache API is missing (not a secure context, some private
//! modes) tiles are fetched each time, as before, after one warning.

use std::cell::RefCell;

use js_sys::{Array, Date, Promise, Uint8Array};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::{JsFuture, spawn_local};
use web_sys::{Cache, Headers, Request, Response, ResponseInit};

use super::cache_index::TileIndex;
use super::cache_rules;
use super::{FetchError, Loaded, Origin, REQUEST_TIMEOUT, status_error};

/// The browser tile cache's default cap, bytes (200 MiB: some 10 000
/// street-map tiles, within what browsers grant a site without asking).
/// Change it with `TileStore::with_cache_cap`.
pub const BROWSER_CACHE_CAP: u64 = 200 << 20;

/// The Cache API cache holding the tiles (a new version, a new name).
const CACHE_NAME: &str = "hexfleet-tiles-v1";
/// Where the index lies in the cache (a host that never resolves, so no
/// tile URL is ever the same).
const INDEX_URL: &str = "https://hexfleet.invalid/index";
/// The header saying when a cached tile was fetched (ms since the epoch).
const FETCHED_HEADER: &str = "x-hexfleet-fetched";
/// The header saying a cached tile's size, bytes (read without its body).
const BYTES_HEADER: &str = "x-hexfleet-bytes";
/// How long after a change the index is stored (changes in between join it).
const INDEX_SAVE_DELAY_MS: i32 = 2_000;

/// What the page knows of its tile cache.
#[derive(Default)]
struct Shared {
    /// The opened cache.
    cache: Option<Cache>,
    /// The Cache API is not usable here: fetch only.
    unusable: bool,
    /// The index, once read.
    index: Option<TileIndex>,
    /// The index changed since last stored.
    dirty: bool,
    /// Storing the index is under way (or waits for its delay).
    saving: bool,
    /// A failed put was reported already (later ones are logged quietly).
    put_failed: bool,
}

thread_local! {
    static SHARED: RefCell<Shared> = RefCell::new(Shared::default());
}

/// A tile found in the cache.
struct Hit {
    bytes: Vec<u8>,
    /// When it was fetched, ms since the epoch (`None`: unknown).
    fetched_ms: Option<u64>,
}

/// Now, milliseconds since the Unix epoch.
fn now_ms() -> u64 {
    Date::now() as u64
}

/// A JavaScript error as text.
fn describe(value: &JsValue) -> String {
    value.as_string().unwrap_or_else(|| format!("{value:?}"))
}

/// Loads the tile at `url` in the background and hands the result to
/// `deliver`: from the cache when it is there (fetched again afterwards,
/// for next time, when stale), else from the network (then cached, and the
/// cache trimmed to `cap` bytes).
pub fn load(url: String, cap: u64, deliver: impl FnOnce(Result<Loaded, FetchError>) + 'static) {
    spawn_local(async move {
        // The cache's keys are normalised URLs: the index keeps those too.
        let url = Request::new_with_str(&url).map_or(url, |r| r.url());
        let Some(cache) = open().await else {
            deliver(fetch(&url).await.map(|bytes| Loaded::Bytes(bytes, Origin::Network)));
            return;
        };
        if let Some(hit) = lookup(&cache, &url).await {
            let size = hit.bytes.len() as u64;
            let age = hit.fetched_ms.and_then(|t| cache_rules::age_from_millis(t, now_ms()));
            deliver(Ok(Loaded::Bytes(hit.bytes, Origin::Disk)));
            note_use(&cache, &url, size).await;
            // An old cached copy was shown; fetch a fresh one for next time.
            if cache_rules::is_stale(age)
                && let Ok(fresh) = fetch(&url).await
                && let Some(response) = tile_response(&fresh)
            {
                store(&cache, &url, &response, fresh.len() as u64, cap).await;
            }
            return;
        }
        match fetch(&url).await {
            Ok(bytes) => {
                // Built before the bytes go: the response holds its own copy.
                let response = tile_response(&bytes);
                let size = bytes.len() as u64;
                deliver(Ok(Loaded::Bytes(bytes, Origin::Network)));
                if let Some(response) = response {
                    store(&cache, &url, &response, size, cap).await;
                }
            }
            Err(err) => deliver(Err(err)),
        }
    });
}

/// One tile from the network, as the store fetched it before the cache.
async fn fetch(url: &str) -> Result<Vec<u8>, FetchError> {
    let request = ehttp::Request::get(url).with_timeout(Some(REQUEST_TIMEOUT));
    match ehttp::fetch_async(request).await {
        Err(err) => Err(FetchError::Unreachable(err)),
        Ok(r) if r.ok => Ok(r.bytes),
        Ok(r) => Err(status_error(r.status, &r.status_text)),
    }
}

/// The page's tile cache, opened the first time; `None` where the Cache API
/// cannot be used (warned about once).
async fn open() -> Option<Cache> {
    let known = SHARED.with_borrow(|s| if s.unusable { Err(()) } else { Ok(s.cache.clone()) });
    match known {
        Err(()) => return None,
        Ok(Some(cache)) => return Some(cache),
        Ok(None) => {}
    }
    match open_cache().await {
        Ok(cache) => Some(SHARED.with_borrow_mut(|s| s.cache.get_or_insert(cache).clone())),
        Err(why) => {
            let first = SHARED.with_borrow_mut(|s| !std::mem::replace(&mut s.unusable, true));
            if first {
                log::warn!("no tile cache in this browser ({why}): tiles are fetched each time");
            }
            None
        }
    }
}

async fn open_cache() -> Result<Cache, String> {
    let window = web_sys::window().ok_or("no window")?;
    if !window.is_secure_context() {
        return Err("not a secure context".to_owned());
    }
    let storage = window.caches().map_err(|e| describe(&e))?;
    // Where the API is missing the getter answers `undefined`.
    if storage.is_undefined() || storage.is_null() {
        return Err("no `caches`".to_owned());
    }
    let opened = JsFuture::from(storage.open(CACHE_NAME)).await.map_err(|e| describe(&e))?;
    opened.dyn_into::<Cache>().map_err(|e| describe(&e))
}

/// The cached response under `url`, if any.
async fn cached(cache: &Cache, url: &str) -> Option<Response> {
    match JsFuture::from(cache.match_with_str(url)).await {
        // `undefined` when there is none.
        Ok(found) => found.dyn_into::<Response>().ok(),
        Err(err) => {
            log::debug!("tile cache: {url} not looked up: {}", describe(&err));
            None
        }
    }
}

/// The tile at `url` from the cache, if it holds one that looks like a tile.
async fn lookup(cache: &Cache, url: &str) -> Option<Hit> {
    let Some(response) = cached(cache, url).await else {
        // Not there (any more): the index must not count it.
        SHARED.with_borrow_mut(|s| {
            if let Some(index) = s.index.as_mut() {
                index.forget(url);
            }
        });
        return None;
    };
    let fetched_ms = header_number(&response, FETCHED_HEADER);
    let body = JsFuture::from(response.array_buffer().ok()?).await.ok()?;
    let bytes = Uint8Array::new(&body).to_vec();
    cache_rules::looks_like_tile(&bytes).then_some(Hit { bytes, fetched_ms })
}

/// The whole number in `response`'s header `name`, if there is one.
fn header_number(response: &Response, name: &str) -> Option<u64> {
    response.headers().get(name).ok().flatten().and_then(|v| v.trim().parse().ok())
}

/// A response holding the tile `bytes`, stamped fetched now; `None` (not
/// cached) if the bytes do not look like a tile or it cannot be built.
fn tile_response(bytes: &[u8]) -> Option<Response> {
    if !cache_rules::looks_like_tile(bytes) {
        return None;
    }
    build_response(bytes).map_err(|e| log::warn!("tile cache: no response built: {}", describe(&e))).ok()
}

fn build_response(bytes: &[u8]) -> Result<Response, JsValue> {
    let headers = Headers::new()?;
    headers.set(FETCHED_HEADER, &now_ms().to_string())?;
    headers.set(BYTES_HEADER, &bytes.len().to_string())?;
    let init = ResponseInit::new();
    init.set_status(200);
    init.set_headers(&headers);
    Response::new_with_opt_js_u8_array_and_init(Some(&Uint8Array::from(bytes)), &init)
}

/// Puts the tile `response` (of `bytes`) under `url`, records it in the
/// index and deletes the least recently used tiles past `cap`.
async fn store(cache: &Cache, url: &str, response: &Response, bytes: u64, cap: u64) {
    if let Err(err) = JsFuture::from(cache.put_with_str(url, response)).await {
        let first = SHARED.with_borrow_mut(|s| !std::mem::replace(&mut s.put_failed, true));
        if first {
            log::warn!("tile cache: {url} not stored: {}", describe(&err));
        } else {
            log::debug!("tile cache: {url} not stored: {}", describe(&err));
        }
        return;
    }
    load_index(cache).await;
    let evict = SHARED.with_borrow_mut(|s| {
        s.index.as_mut().map_or_else(Vec::new, |index| {
            index.used(url, bytes, now_ms());
            index.take_evictions(cap)
        })
    });
    if !evict.is_empty() {
        log::info!("tile cache over {} MiB: {} least recently used tiles deleted", cap >> 20, evict.len());
    }
    for old in &evict {
        if let Err(err) = JsFuture::from(cache.delete_with_str(old)).await {
            log::warn!("tile cache: {old} not deleted: {}", describe(&err));
        }
    }
    save_soon(cache);
}

/// The cached tile at `url`, of `bytes`, was shown now.
async fn note_use(cache: &Cache, url: &str, bytes: u64) {
    load_index(cache).await;
    SHARED.with_borrow_mut(|s| {
        if let Some(index) = s.index.as_mut() {
            index.used(url, bytes, now_ms());
        }
    });
    save_soon(cache);
}

/// Reads the index the first time it is needed, then looks for cached
/// tiles it missed (in the background).
async fn load_index(cache: &Cache) {
    if SHARED.with_borrow(|s| s.index.is_some()) {
        return;
    }
    let index = index_text(cache).await.map_or_else(TileIndex::default, |t| TileIndex::from_json(&t));
    // Loads started together: the first to finish is kept (the index may
    // have changed since).
    let first = SHARED.with_borrow_mut(|s| {
        if s.index.is_some() {
            return false;
        }
        s.index = Some(index);
        true
    });
    if first {
        spawn_local(find_missed(cache.clone()));
    }
}

/// The stored index's JSON, if there is one.
async fn index_text(cache: &Cache) -> Option<String> {
    let response = cached(cache, INDEX_URL).await?;
    JsFuture::from(response.text().ok()?).await.ok()?.as_string()
}

/// Adds to the index the cached tiles it does not know (sizes and times
/// from their headers, no body read).
async fn find_missed(cache: Cache) {
    let listed = match JsFuture::from(cache.keys()).await {
        Ok(listed) => listed,
        Err(err) => {
            log::debug!("tile cache: keys not listed: {}", describe(&err));
            return;
        }
    };
    let Ok(keys) = listed.dyn_into::<Array>() else { return };
    let urls: Vec<String> = keys.iter().filter_map(|k| k.dyn_into::<Request>().ok()).map(|r| r.url()).collect();
    let missed: Vec<String> = SHARED.with_borrow(|s| {
        let known = |url: &String| s.index.as_ref().is_some_and(|index| index.contains(url));
        urls.into_iter().filter(|url| url != INDEX_URL && !known(url)).collect()
    });
    if missed.is_empty() {
        return;
    }
    let mut found = 0usize;
    for url in &missed {
        let Some(response) = cached(&cache, url).await else { continue };
        let (Some(bytes), used) = (header_number(&response, BYTES_HEADER), header_number(&response, FETCHED_HEADER))
        else {
            continue;
        };
        SHARED.with_borrow_mut(|s| {
            if let Some(index) = s.index.as_mut().filter(|index| !index.contains(url)) {
                index.used(url, bytes, used.unwrap_or(0));
                found += 1;
            }
        });
    }
    if found > 0 {
        log::info!("tile cache: {found} cached tiles the index had missed added to it");
        save_soon(&cache);
    }
}

/// Stores the index a little later, once for all the changes until then.
fn save_soon(cache: &Cache) {
    let start = SHARED.with_borrow_mut(|s| {
        s.dirty = true;
        !std::mem::replace(&mut s.saving, true)
    });
    if start {
        spawn_local(save_index(cache.clone()));
    }
}

async fn save_index(cache: Cache) {
    loop {
        sleep_ms(INDEX_SAVE_DELAY_MS).await;
        let json = SHARED.with_borrow_mut(|s| {
            s.dirty = false;
            s.index.as_ref().and_then(TileIndex::to_json)
        });
        if let Some(json) = json {
            let stored = match Response::new_with_opt_str(Some(json.as_str())) {
                Ok(response) => JsFuture::from(cache.put_with_str(INDEX_URL, &response)).await.map(drop),
                Err(err) => Err(err),
            };
            if let Err(err) = stored {
                log::warn!("tile cache: index not stored: {}", describe(&err));
            }
        }
        // Changed while storing: once more.
        let again = SHARED.with_borrow_mut(|s| {
            s.saving = s.dirty;
            s.dirty
        });
        if !again {
            break;
        }
    }
}

/// Waits `ms` milliseconds (at once if no timer can be set).
async fn sleep_ms(ms: i32) {
    let Some(window) = web_sys::window() else { return };
    let mut set = false;
    // The executor runs before `Promise::new` returns.
    let timer = Promise::new(&mut |resolve, _reject| {
        set = window.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms).is_ok();
    });
    if set {
        drop(JsFuture::from(timer).await);
    }
}
