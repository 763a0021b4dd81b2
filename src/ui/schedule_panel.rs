//! What the schedule waits for: landing pads at the bases (how many UAVs
//! take off or land at once, the interval between two movements on a pad)
//! and a uniform fleet's batteries (how many, and how long one charges).

use std::ops::RangeInclusive;

use hexfleet_core::base::Pads;
use hexfleet_core::fleet::Batteries;
use hexfleet_core::limits;

/// The words of one optional count-and-time setting.
struct Words {
    /// The checkbox's label.
    label: &'static str,
    /// Its tooltip.
    hover: &'static str,
    /// The count's unit ("pads").
    count: &'static str,
    /// The time's tooltip.
    time: &'static str,
}

/// How a setting splits into its count and time, and is built from them.
type Convert<T> = (fn(T) -> (u32, f64), fn(u32, f64) -> T);

/// An optional count and time in seconds, as `T` (`parts` splits one,
/// `make` builds one): a checkbox (off: `None`), then both values.
/// Returns whether anything changed.
fn count_and_time_ui<T: Copy>(
    ui: &mut egui::Ui,
    words: &Words,
    setting: &mut Option<T>,
    (parts, make): Convert<T>,
    default: (u32, f64),
    (max_count, time_range): (u32, RangeInclusive<f64>),
) -> bool {
    let mut value = setting.map(parts);
    let mut on = value.is_some();
    let mut changed = false;
    ui.horizontal(|ui| {
        if ui.checkbox(&mut on, words.label).on_hover_text(words.hover).changed() {
            value = on.then_some(value.unwrap_or(default));
            changed = true;
        }
        if let Some((count, time)) = &mut value {
            let c = ui.add(egui::DragValue::new(count).range(1..=max_count).suffix(format!(" {}", words.count)));
            let t = ui
                .add(egui::DragValue::new(time).range(time_range).speed(1.0).max_decimals(0).suffix(" s"))
                .on_hover_text(words.time);
            changed |= c.changed() || t.changed();
        }
    });
    if changed {
        *setting = value.map(|(count, time)| make(count, time));
    }
    changed
}

/// The pads' words.
const PAD_WORDS: Words = Words {
    label: "Landing pads",
    hover: "How many UAVs may take off or land at once at each base (off: unlimited)",
    count: "pads",
    time: "Least time between two take-offs or landings on one pad",
};

/// The batteries' words.
const BATTERY_WORDS: Words = Words {
    label: "Batteries",
    hover: "How many batteries each UAV has: a swap waits for a charged one (off: always one charged)",
    count: "each",
    time: "Time a battery charges after its landing",
};

/// The landing pads every base has (`None`: unlimited). Returns whether they changed.
pub fn pads_ui(ui: &mut egui::Ui, pads: &mut Option<Pads>) -> bool {
    let convert: Convert<Pads> = (|p| (p.count, p.interval_s), |count, interval_s| Pads { count, interval_s });
    let default = (1, hexfleet_core::base::DEFAULT_PAD_INTERVAL_S);
    count_and_time_ui(ui, &PAD_WORDS, pads, convert, default, (limits::MAX_PADS, limits::PAD_INTERVAL_S))
}

/// A uniform fleet's batteries (`None`: always one charged). Returns whether they changed.
pub fn batteries_ui(ui: &mut egui::Ui, batteries: &mut Option<Batteries>) -> bool {
    let convert: Convert<Batteries> = (|b| (b.count, b.charge_s), |count, charge_s| Batteries { count, charge_s });
    let limits = (limits::MAX_BATTERIES, limits::CHARGE_S);
    count_and_time_ui(ui, &BATTERY_WORDS, batteries, convert, (2, 3600.0), limits)
}
