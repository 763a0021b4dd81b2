//! Colours of the map: the core's palette (shared with the KML export).

pub use hexfleet_core::palette::*;
