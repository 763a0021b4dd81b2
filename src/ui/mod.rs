//! Panels and the map view.

pub mod area_editor;
pub mod background;
pub mod bases_panel;
pub mod drag;
pub mod image_export;
pub mod legend;
pub mod map_overlay;
pub mod map_view;
pub mod metrics_panel;
pub mod mission_clock;
pub mod mission_layer;
pub mod picture;
pub mod probe;
pub mod scenario_panel;
pub mod schedule_panel;
pub mod sensor_control;
pub mod terrain_layer;
pub mod timeline;
pub mod uav_menu;
pub mod wind_control;
