//! Synthetic fields that the benchmarks (`hexfleet bench`) and the tests
//! share: a square with no-fly zones around its centre, where the sink is,
//! and a concave field with zones spread over it.

use glam::DVec2;

use crate::area::AreaSpec;
use crate::assign::Method;
use crate::error::PlanError;
use crate::mission::Mission;
use crate::scenario::Scenario;

/// The zones of [`square_with_zone`], beside a sink at the square's centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneBySink {
    /// None: the open square.
    Open,
    /// A wall 40 m wide and 80 % of the side long (800 m on a 1 km
    /// square), its west edge 40 m east of the centre.
    Wall,
    /// A square a fifth of the side wide (200 m on 1 km), its west edge 40 m
    /// east of the centre, across the centre's row.
    Square,
}

impl ZoneBySink {
    /// Every kind, in display order.
    pub const ALL: [ZoneBySink; 3] = [ZoneBySink::Open, ZoneBySink::Wall, ZoneBySink::Square];

    /// The kind's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            ZoneBySink::Open => "open",
            ZoneBySink::Wall => "wall",
            ZoneBySink::Square => "square",
        }
    }
}

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` as a ring.
fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<DVec2> {
    vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
}

/// A square field of `side_m` metres at the default mission's origin with
/// the sink at its centre (the default sink) and `zone` beside it (no
/// margin), planned by `method` with `uavs` UAVs.
pub fn square_with_zone(side_m: f64, zone: ZoneBySink, uavs: usize, method: Method) -> Result<Scenario, PlanError> {
    let s = side_m;
    let c = 0.5 * s;
    let zones = match zone {
        ZoneBySink::Open => Vec::new(),
        ZoneBySink::Wall => vec![rectangle(c + 0.04 * s, 0.1 * s, c + 0.08 * s, 0.9 * s)],
        ZoneBySink::Square => vec![rectangle(c + 0.04 * s, c - 0.1 * s, c + 0.24 * s, c + 0.1 * s)],
    };
    let area = AreaSpec::from_local(&[rectangle(0.0, 0.0, s, s)], &zones, 0.0, &Mission::default());
    let mut scenario = Scenario::polygon(area)?;
    scenario.uavs = uavs;
    scenario.method = method;
    Ok(scenario)
}

/// A concave field (a square of side `side_m` with a notch cut from its
/// north side) with `zones` small no-fly quadrilaterals spread over it and a
/// 10 m margin, at the default mission's origin.
pub fn notched_with_zones(side_m: f64, zones: usize) -> AreaSpec {
    let scaled =
        |points: &[(f64, f64)]| -> Vec<DVec2> { points.iter().map(|&(x, y)| DVec2::new(x, y) * side_m).collect() };
    let field =
        scaled(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.65, 1.0), (0.6, 0.7), (0.4, 0.7), (0.35, 1.0), (0.0, 1.0)]);
    let per_row = (zones as f64).sqrt().ceil().max(1.0) as usize;
    let no_fly: Vec<Vec<DVec2>> = (0..zones)
        .map(|k| {
            let (i, j) = ((k % per_row) as f64, (k / per_row) as f64);
            let (x, y) = ((i + 0.5) / per_row as f64 * 0.9 + 0.05, (j + 0.5) / per_row as f64 * 0.6 + 0.05);
            let s = 0.25 / per_row as f64;
            scaled(&[(x, y), (x + s, y + 0.1 * s), (x + 0.8 * s, y + s), (x - 0.15 * s, y + 0.6 * s)])
        })
        .collect();
    AreaSpec::from_local(&[field], &no_fly, 10.0, &Mission::default())
}

/// `count` points drawn uniformly in the square `[0, side_m]²` by a
/// generator seeded with `seed` (xorshift64*), rounded to the centimetre
/// and kept distinct: the points of the points benchmark.
pub fn random_points(count: usize, side_m: f64, seed: u64) -> Vec<crate::points::PointOfInterest> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut seen = std::collections::HashSet::new();
    let mut points = Vec::with_capacity(count);
    while points.len() < count {
        let (x, y) = ((next() * side_m * 100.0).round(), (next() * side_m * 100.0).round());
        if seen.insert((x as i64, y as i64)) {
            points.push(crate::points::PointOfInterest { x_m: x / 100.0, y_m: y / 100.0, name: None, hover_s: None });
        }
    }
    points
}
