//! The map background as the app holds it: the tile store of the chosen
//! source (replaced when the source changes), the layer that draws it, and
//! the View → Background menu.

use std::path::PathBuf;
use std::sync::Arc;

use crate::tiles::layer::TileLayer;
use crate::tiles::{Background, BackgroundKind, TileStore};
use crate::ui::map_view::Tiles;

/// The app's map background.
pub struct MapBackground {
    store: Option<TileStore>,
    layer: TileLayer,
    cache_dir: Option<PathBuf>,
    /// Why the custom source is not used, if it is not.
    problem: Option<String>,
    /// The custom URL being typed (applied with Enter or "Use").
    draft_url: String,
    draft_attribution: String,
}

impl MapBackground {
    /// A background whose tiles are cached on disk under `cache_dir`.
    pub fn new(cache_dir: Option<PathBuf>, setting: &Background) -> MapBackground {
        MapBackground {
            store: None,
            layer: TileLayer::default(),
            cache_dir,
            problem: None,
            draft_url: setting.custom_url.clone(),
            draft_attribution: setting.custom_attribution.clone(),
        }
    }

    /// Follows `setting` (a new store when the source changed) and takes the
    /// tiles that arrived; `ctx` is repainted when more arrive.
    pub fn sync(&mut self, setting: &Background, ctx: &egui::Context) {
        match setting.source() {
            Ok(None) => {
                self.store = None;
                self.problem = None;
            }
            Ok(Some(source)) => {
                self.problem = None;
                if self.store.as_ref().is_none_or(|s| *s.source() != source) {
                    let repaint = ctx.clone();
                    self.store = Some(TileStore::new(
                        source,
                        self.cache_dir.clone(),
                        Arc::new(move || repaint.request_repaint()),
                    ));
                    self.layer = TileLayer::default();
                }
            }
            Err(err) => {
                self.store = None;
                self.problem = Some(err.to_string());
            }
        }
        if let Some(store) = &mut self.store {
            store.poll();
            // Timeouts and retries happen on their own, not only when the user moves the map.
            if let Some(next) = store.next_deadline() {
                ctx.request_repaint_after(next + web_time::Duration::from_millis(50));
            }
        }
    }

    /// The layer and store to draw, if tiles are on.
    pub fn tiles(&mut self) -> Option<Tiles<'_>> {
        self.store.as_mut().map(|store| (&mut self.layer, store))
    }

    /// The store, if tiles are on.
    pub fn store_mut(&mut self) -> Option<&mut TileStore> {
        self.store.as_mut()
    }

    /// The store, if tiles are on.
    pub fn store(&self) -> Option<&TileStore> {
        self.store.as_ref()
    }

    /// Why the custom source is not used, if it is not.
    pub fn problem(&self) -> Option<&str> {
        self.problem.as_deref()
    }

    /// The View → Background menu; returns whether `setting` changed.
    pub fn menu_ui(&mut self, ui: &mut egui::Ui, setting: &mut Background) -> bool {
        let before = setting.clone();
        ui.radio_value(&mut setting.kind, BackgroundKind::Off, "Off");
        ui.radio_value(&mut setting.kind, BackgroundKind::Map, "Map (OpenStreetMap)");
        ui.radio_value(&mut setting.kind, BackgroundKind::Custom, "Custom tile URL");
        ui.add_enabled_ui(setting.kind == BackgroundKind::Custom, |ui| {
            ui.label("URL template ({z}, {x}, {y}; {s} optional)");
            let url = ui.add(
                egui::TextEdit::singleline(&mut self.draft_url)
                    .hint_text("http://localhost:8080/{z}/{x}/{y}.png")
                    .desired_width(320.0),
            );
            ui.label("Attribution");
            let attribution = ui.add(
                egui::TextEdit::singleline(&mut self.draft_attribution)
                    .hint_text("© the tiles' owner")
                    .desired_width(320.0),
            );
            let entered =
                (url.lost_focus() || attribution.lost_focus()) && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui.button("Use").clicked() || entered {
                self.draft_url.trim().clone_into(&mut setting.custom_url);
                self.draft_attribution.trim().clone_into(&mut setting.custom_attribution);
            }
        });
        if let Some(problem) = &self.problem {
            ui.colored_label(ui.visuals().error_fg_color, problem);
        }
        *setting != before
    }
}
