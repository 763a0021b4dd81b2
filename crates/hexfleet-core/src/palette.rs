//! Colours of a plan: one distinct colour per UAV, greys for the rest. The
//! app draws with them and the KML export styles with them.

/// An sRGB colour with alpha, 8 bits a channel.
pub type Rgba8 = [u8; 4];

/// Unassigned cells.
pub const UNASSIGNED: Rgba8 = [196, 198, 204, 255];
/// The sink cell.
pub const SINK: Rgba8 = [38, 42, 52, 255];
/// The marker drawn on the sink.
pub const SINK_MARK: Rgba8 = [250, 250, 250, 255];
/// The marker drawn on each start cell.
pub const START_MARK: Rgba8 = [30, 30, 30, 230];
/// The area outline.
pub const OUTLINE: Rgba8 = [60, 64, 72, 255];
/// No-fly zone outlines (a dark crimson, apart from every UAV colour).
pub const NO_FLY: Rgba8 = [150, 0, 40, 255];
/// No-fly zone hatching.
pub const NO_FLY_HATCH: Rgba8 = [150, 0, 40, 140];
/// The map background.
pub const BACKGROUND: Rgba8 = [236, 238, 242, 255];

/// Twelve well-separated colours, used first.
const BASE: [Rgba8; 12] = [
    [66, 133, 244, 255],
    [234, 67, 53, 255],
    [52, 168, 83, 255],
    [251, 188, 5, 255],
    [171, 71, 188, 255],
    [0, 172, 193, 255],
    [255, 112, 67, 255],
    [124, 179, 66, 255],
    [92, 107, 192, 255],
    [240, 98, 146, 255],
    [141, 110, 99, 255],
    [38, 166, 154, 255],
];

/// The fill colour of UAV `uav`: twelve fixed colours, then hues spaced by the golden angle.
pub fn uav_color(uav: usize) -> Rgba8 {
    if let Some(c) = BASE.get(uav) {
        return *c;
    }
    let hue = (uav as f32 * 137.507_77).rem_euclid(360.0);
    let lightness = if uav.is_multiple_of(2) { 0.55 } else { 0.45 };
    hsl(hue, 0.62, lightness)
}

/// The tour colour of UAV `uav`: its fill colour, darker.
pub fn tour_color(uav: usize) -> Rgba8 {
    let [r, g, b, _] = uav_color(uav);
    let dark = |c: u8| (f32::from(c) * 0.55) as u8;
    [dark(r), dark(g), dark(b), 255]
}

/// The line colour of sortie `sortie` (0-based) of UAV `uav`: its tour
/// colour, then lighter, then darker, in turn, so that neighbouring sorties
/// of one UAV tell apart on the map and in the timeline.
pub fn sortie_color(uav: usize, sortie: usize) -> Rgba8 {
    let [r, g, b, _] = uav_color(uav);
    let shade = |c: u8| match sortie % 3 {
        0 => f32::from(c) * 0.55,
        1 => f32::from(c) + (255.0 - f32::from(c)) * 0.7,
        _ => f32::from(c) * 0.22,
    };
    [shade(r) as u8, shade(g) as u8, shade(b) as u8, 255]
}

/// HSL (hue in degrees, saturation and lightness in [0, 1]) to sRGB bytes.
fn hsl(hue: f32, saturation: f32, lightness: f32) -> Rgba8 {
    let c = (1.0 - (2.0 * lightness - 1.0).abs()) * saturation;
    let h = hue / 60.0;
    let x = c * (1.0 - (h.rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = lightness - c / 2.0;
    let byte = |v: f32| ((v + m).clamp(0.0, 1.0) * 255.0).round() as u8;
    [byte(r), byte(g), byte(b), 255]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_sixty_four_uav_colours_are_distinct() {
        let colours: Vec<Rgba8> = (0..64).map(uav_color).collect();
        for (i, a) in colours.iter().enumerate() {
            for b in &colours[i + 1..] {
                assert_ne!(a, b);
            }
            assert_ne!(*a, UNASSIGNED);
        }
    }
}
