//! File → Export image…: the size dialog, then the picture of the map as
//! shown (same centre, rotation and extent, scaled to the picture), with
//! its legend, scale bar, north arrow and attribution, as a PNG file
//! (desktop: a save dialog and an atomic write; browser: a download).
//!
//! The picture waits (at most [`TILE_WAIT`]) for the tiles it shows, then
//! renders through [`crate::ui::picture`] and reads back frame by frame.

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::grid::CellId;
use hexfleet_core::mission::Mission;
use web_time::{Duration, Instant};

use crate::files::FileStatus;
use crate::render::scene::{MapView, Scene};
use crate::tiles::TileStore;
use crate::tiles::layer::visible_tiles;
use crate::ui::picture::{self, PendingPicture, PictureInput};

/// Longest wait for the picture's tiles.
pub const TILE_WAIT: Duration = Duration::from_secs(10);
/// The sizes offered with one click.
pub const PRESETS: [[u32; 2]; 3] = [[1280, 800], [1920, 1080], [3840, 2160]];
/// The name the picture is offered under.
pub const FILE_NAME: &str = "hexfleet-map.png";

/// Where the picture goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// A file (desktop).
    File(std::path::PathBuf),
    /// A download (browser).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    Download,
}

/// A picture waiting for its tiles.
struct Waiting {
    size: [u32; 2],
    view: MapView,
    since: Instant,
    target: Target,
}

/// The export's state: the dialog, a picture waiting for tiles, one on the GPU.
#[derive(Default)]
pub struct ImageExport {
    dialog: Option<[u32; 2]>,
    last_size: Option<[u32; 2]>,
    waiting: Option<Waiting>,
    rendering: Option<(PendingPicture, [u32; 2], Target)>,
    /// Natively: the PNG being encoded and written on its own thread.
    delivering: Option<std::sync::mpsc::Receiver<FileStatus>>,
}

/// What the picture draws (the app's current state).
pub struct Source<'a> {
    /// The map's instances.
    pub scene: &'a Arc<Scene>,
    /// The geo-reference.
    pub mission: &'a Mission,
    /// The legend (cells per UAV, sink), if shown.
    pub legend: Option<(Vec<usize>, CellId)>,
    /// The tiles, if on.
    pub tiles: Option<&'a mut TileStore>,
}

/// The view of a `size` picture showing what `view` shows in `map_pt`.
pub fn picture_view(view: &MapView, map_pt: DVec2, size: [u32; 2]) -> MapView {
    let factor = (f64::from(size[0]) / map_pt.x.max(1.0)).min(f64::from(size[1]) / map_pt.y.max(1.0));
    MapView { points_per_m: view.points_per_m * factor, ..*view }
}

impl ImageExport {
    /// Opens the size dialog.
    pub fn open_dialog(&mut self) {
        self.dialog = Some(self.last_size.unwrap_or([1920, 1080]));
    }

    /// Whether a picture is being made.
    pub fn busy(&self) -> bool {
        self.waiting.is_some() || self.rendering.is_some() || self.delivering.is_some()
    }

    /// The size dialog; starts the export of the map `view` (shown in
    /// `map_pt` points) when the user confirms.
    pub fn dialog_ui(&mut self, ctx: &egui::Context, view: &MapView, map_pt: Option<DVec2>) {
        let Some(mut size) = self.dialog else { return };
        let mut open = true;
        let mut start = false;
        egui::Window::new("Export image").collapsible(false).resizable(false).open(&mut open).show(ctx, |ui| {
            ui.horizontal(|ui| {
                ui.label("Width");
                ui.add(egui::DragValue::new(&mut size[0]).range(16..=picture::MAX_SIDE).suffix(" px"));
                ui.label("Height");
                ui.add(egui::DragValue::new(&mut size[1]).range(16..=picture::MAX_SIDE).suffix(" px"));
            });
            ui.horizontal(|ui| {
                for preset in PRESETS {
                    if ui.selectable_label(size == preset, format!("{}×{}", preset[0], preset[1])).clicked() {
                        size = preset;
                    }
                }
            });
            ui.label("The map as shown: cells, tours, area, zones, legend, scale bar and attribution.");
            let export = ui.button("Export PNG…");
            crate::ui::probe::mark(ui, "image_export.export", &export);
            start = export.clicked();
        });
        self.dialog = open.then_some(size);
        if start && let Some(map_pt) = map_pt {
            self.dialog = None;
            self.last_size = Some(size);
            if let Some(target) = pick_target() {
                self.start(view, map_pt, size, target);
            }
        }
    }

    /// Starts a picture of `size` of the map `view` shown in `map_pt` points, for `target`.
    pub fn start(&mut self, view: &MapView, map_pt: DVec2, size: [u32; 2], target: Target) {
        self.waiting = Some(Waiting { size, view: picture_view(view, map_pt, size), since: Instant::now(), target });
    }

    /// Advances the export by a frame; returns the outcome once there is one.
    pub fn advance(&mut self, render_state: Option<&egui_wgpu::RenderState>, source: Source<'_>) -> Option<FileStatus> {
        if let Some(delivering) = &self.delivering {
            let status = match delivering.try_recv() {
                Ok(status) => status,
                Err(std::sync::mpsc::TryRecvError::Empty) => return None,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    FileStatus::Failed("export image: the encoder stopped".into())
                }
            };
            self.delivering = None;
            return Some(status);
        }
        if let Some(waiting) = &self.waiting {
            let Some(rs) = render_state else {
                self.waiting = None;
                return Some(FileStatus::Failed("export image: no GPU renderer".into()));
            };
            let size_pt = DVec2::new(f64::from(waiting.size[0]), f64::from(waiting.size[1]));
            let mut tiles = source.tiles;
            if let Some(store) = tiles.as_deref_mut() {
                let frame = hexfleet_core::geo::GeoFrame::new(source.mission);
                let mut keys = visible_tiles(&waiting.view, size_pt, 1.0, &frame, store.source().max_zoom).keys;
                keys.extend(crate::tiles::layer::parents_of_failed(&keys, store));
                store.request(&keys);
                if !keys.iter().all(|&k| store.is_settled(k)) && waiting.since.elapsed() < TILE_WAIT {
                    return None;
                }
            }
            let waiting = self.waiting.take()?;
            let input = PictureInput {
                size: waiting.size,
                view: waiting.view,
                scene: Arc::clone(source.scene),
                mission: source.mission,
                legend: source.legend,
                tiles,
            };
            match picture::submit(&rs.device, &rs.queue, input) {
                Ok((pending, _)) => self.rendering = Some((pending, waiting.size, waiting.target)),
                Err(err) => return Some(FileStatus::Failed(format!("export image: {err}"))),
            }
        }
        let (pending, size, _) = self.rendering.as_ref()?;
        let rgba = pending.poll(&render_state?.device)?;
        let size = *size;
        let (_, _, target) = self.rendering.take()?;
        let rgba = match rgba {
            Ok(rgba) => rgba,
            Err(err) => return Some(FileStatus::Failed(format!("export image: {err}"))),
        };
        let encode = move || match picture::encode_png(rgba, size) {
            Ok(png) => deliver(&target, &png, size),
            Err(err) => FileStatus::Failed(format!("export image: {err}")),
        };
        // Natively the PNG is encoded and written off the UI thread (seconds
        // at 8192²); the browser has one thread.
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (sender, receiver) = std::sync::mpsc::channel();
            let spawned =
                std::thread::Builder::new().name("hexfleet image".into()).spawn(move || drop(sender.send(encode())));
            match spawned {
                Ok(_) => {
                    self.delivering = Some(receiver);
                    None
                }
                Err(err) => Some(FileStatus::Failed(format!("export image: no thread: {err}"))),
            }
        }
        #[cfg(target_arch = "wasm32")]
        Some(encode())
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn pick_target() -> Option<Target> {
    rfd::FileDialog::new().add_filter("PNG image", &["png"]).set_file_name(FILE_NAME).save_file().map(Target::File)
}

#[cfg(target_arch = "wasm32")]
#[allow(clippy::unnecessary_wraps)] // the desktop's dialog may be cancelled
fn pick_target() -> Option<Target> {
    Some(Target::Download)
}

fn deliver(target: &Target, png: &[u8], size: [u32; 2]) -> FileStatus {
    match target {
        #[cfg(not(target_arch = "wasm32"))]
        Target::File(path) => match hexfleet_core::io::write_atomic(path, png) {
            Ok(()) => FileStatus::Done(format!("image {}×{} saved to {}", size[0], size[1], path.display())),
            Err(err) => FileStatus::Failed(format!("cannot save {}: {err}", path.display())),
        },
        #[cfg(target_arch = "wasm32")]
        Target::File(_) => FileStatus::Failed("no files in the browser".into()),
        #[cfg(target_arch = "wasm32")]
        Target::Download => {
            crate::files::download_bytes(FILE_NAME, png.to_vec());
            FileStatus::Done(format!("image {}×{} offered as the download {FILE_NAME}", size[0], size[1]))
        }
        #[cfg(not(target_arch = "wasm32"))]
        Target::Download => FileStatus::Failed("downloads are the browser's".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_picture_shows_what_the_map_shows() {
        let view = MapView { centre_m: DVec2::new(10.0, 20.0), points_per_m: 2.0, rotation_rad: 0.3 };
        let p = picture_view(&view, DVec2::new(800.0, 500.0), [1600, 1200]);
        // Twice as wide, 2.4 times as high: scaled by 2, same centre and turn.
        assert_eq!((p.points_per_m, p.centre_m, p.rotation_rad), (4.0, view.centre_m, 0.3));
    }
}
