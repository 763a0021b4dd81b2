//! The paper's published figures (its Table I and what it states of Jain's
//! index on cells) and one row of this run's evaluation set beside them:
//! what `hexfleet paper` prints and its charts draw.

use hexfleet_core::{Method, Plan};

use crate::timed::Timings;

/// What the paper states of Jain's index on cells (Fig. 6), per method:
/// `(method, side, value, at least)`: "better than 0.98" up to 250 m for
/// both methods, 1 for cluster formation and 0.76 for the coalition game
/// at 400 m.
pub const PAPER_JAIN_CELLS: [(Method, u32, f64, bool); 6] = [
    (Method::Cluster, 200, 0.98, true),
    (Method::Cluster, 250, 0.98, true),
    (Method::Cluster, 400, 1.0, false),
    (Method::Coalition, 200, 0.98, true),
    (Method::Coalition, 250, 0.98, true),
    (Method::Coalition, 400, 0.76, false),
];

/// One configuration and method of the evaluation.
pub struct Row {
    /// Side of the square area, metres.
    pub side: u32,
    /// The method.
    pub method: Method,
    /// Its plan.
    pub plan: Plan,
    /// Median phase times.
    pub timings: Timings,
}

/// The paper's Table I: side (m), cells, cluster time (s), coalition time (s), switches, iterations.
pub const TABLE_ONE: [(u32, usize, f64, f64, usize, usize); 5] = [
    (200, 39, 0.016, 62.9, 34, 4),
    (250, 63, 0.016, 61.8, 58, 5),
    (300, 85, 0.016, 151.0, 80, 6),
    (350, 120, 0.047, 774.0, 115, 8),
    (400, 161, 0.047, 12300.0, 156, 9),
];
