//! The panels' numeric input: a drag value over the core's range that
//! never clamps a value it merely shows.

/// A drag value over `range` that leaves a shown value alone.
pub fn drag<'a>(
    value: &'a mut f64,
    range: std::ops::RangeInclusive<f64>,
    speed: f64,
    suffix: &str,
) -> egui::DragValue<'a> {
    egui::DragValue::new(value)
        .range(range)
        .clamp_existing_to_range(false)
        .update_while_editing(false)
        .speed(speed)
        .suffix(suffix)
}
