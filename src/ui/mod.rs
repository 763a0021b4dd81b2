//! Panels and the map view.

pub mod area_editor;
pub mod legend;
pub mod map_view;
pub mod metrics_panel;
pub mod scenario_panel;
pub mod timeline;
