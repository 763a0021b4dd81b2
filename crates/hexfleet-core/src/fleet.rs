//! The fleet: what each UAV can fly (speed, hover time, endurance) and the
//! battery swaps between its sorties.
//!
//! A scenario's [`Fleet`] is either *uniform* (`uavs` identical UAVs flying
//! the mission's speed and hover time, with one optional endurance) or a
//! list of [`UavType`]s, one per UAV, which may mix types. [`Fleet::resolve`]
//! checks it and gives every UAV as a [`Uav`].
//!
//! A sortie may use at most `(1 − reserve) × endurance` seconds of flight,
//! hover included: the *usable* endurance. A UAV without an endurance flies
//! all its cells in one sortie.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::cells::CellId;
use crate::error::PlanError;
use crate::limits;
use crate::mission::Mission;
use crate::wind::{Airflow, Stretch};

/// Longest UAV name, in characters.
pub const MAX_NAME_CHARS: usize = 64;

/// One UAV of a mixed fleet, as a fleet file or the fleet table gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavType {
    /// What the operator calls it.
    pub name: String,
    /// Cruise airspeed, metres per second (its ground speed in calm air).
    pub speed_mps: f64,
    /// Hover (data collection) time over each cell, seconds.
    pub hover_s: f64,
    /// The strongest wind (gusts included) it may fly in, metres per
    /// second; `None`: no limit but the ground-speed floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wind_mps: Option<f64>,
    /// Seconds of flight per battery, hover included; `None`: unlimited (one sortie).
    #[serde(default)]
    pub endurance_s: Option<f64>,
    /// Climb speed, metres per second.
    #[serde(default = "default_climb")]
    pub climb_mps: f64,
    /// Descent speed, metres per second.
    #[serde(default = "default_descent")]
    pub descent_mps: f64,
    /// The name of the base it flies from; `None`: spread over the bases in order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Its batteries and their charging time; `None`: a charged battery
    /// is always at hand (swaps never wait).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub batteries: Option<Batteries>,
}

/// A UAV's set of batteries: a swap takes the next battery in turn, which
/// must have charged since it last flew.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Batteries {
    /// How many batteries the UAV has (1 or more).
    pub count: u32,
    /// Seconds a battery needs from landing until it is charged again.
    pub charge_s: f64,
}

impl Batteries {
    /// Checks the count and the charging time.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(1..=limits::MAX_BATTERIES).contains(&self.count) {
            return Err(PlanError::InvalidValue {
                field: "batteries.count",
                value: f64::from(self.count),
                reason: format!("must be within 1 to {}", limits::MAX_BATTERIES),
            });
        }
        limits::check("batteries.charge_s", self.charge_s, &limits::CHARGE_S, " s")?;
        Ok(())
    }

    /// Parses `COUNT` or `COUNT:CHARGE_S` (`4:1800`: four batteries, 30
    /// minutes to charge one; a count alone charges in no time).
    pub fn parse(text: &str) -> Result<Batteries, PlanError> {
        let bad = || PlanError::Fleet(format!("batteries {text:?} is not COUNT or COUNT:CHARGE_S"));
        let (count, charge) = text.split_once(':').unwrap_or((text, "0"));
        let count = count.trim().parse::<u32>().map_err(|_| bad())?;
        let charge_s = charge.trim().parse::<f64>().map_err(|_| bad())?;
        let batteries = Batteries { count, charge_s };
        batteries.validate()?;
        Ok(batteries)
    }
}

fn default_climb() -> f64 {
    crate::mission::DEFAULT_CLIMB_MPS
}

fn default_descent() -> f64 {
    crate::mission::DEFAULT_DESCENT_MPS
}

/// The fleet of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fleet {
    /// One entry per UAV; empty for a uniform fleet (the mission's speed
    /// and hover time, [`Fleet::endurance_s`]).
    pub uavs: Vec<UavType>,
    /// Endurance of every UAV of a uniform fleet, seconds; `None`: unlimited.
    pub endurance_s: Option<f64>,
    /// Time at the sink between two sorties of a UAV (battery swap), seconds.
    pub turnaround_s: f64,
    /// Fraction of the endurance kept unused (0.2: a sortie uses at most 80 %).
    pub reserve: f64,
    /// Fly only the UAVs the mission needs (the balanced method, a uniform
    /// fleet): the plan is made for every fleet size that could match the
    /// shortest mission time, and the one with the shortest mission time,
    /// then the shortest total distance, is kept; the other UAVs stay at
    /// the base. `false`: every UAV flies.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub only_needed: bool,
    /// The batteries of every UAV of a uniform fleet; `None`: swaps never
    /// wait for a charged battery.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batteries: Option<Batteries>,
    /// The strongest wind every UAV of a uniform fleet may fly in, m/s;
    /// `None`: no limit but the ground-speed floor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_wind_mps: Option<f64>,
}

impl Default for Fleet {
    /// A uniform fleet without endurance, 120 s swaps, a 20 % reserve.
    fn default() -> Fleet {
        Fleet {
            uavs: Vec::new(),
            endurance_s: None,
            turnaround_s: 120.0,
            reserve: 0.2,
            only_needed: false,
            batteries: None,
            max_wind_mps: None,
        }
    }
}

/// A UAV as the planner uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct Uav {
    /// Its name.
    pub name: String,
    /// Cruise airspeed, metres per second.
    pub speed_mps: f64,
    /// Hover time over each cell, seconds.
    pub hover_s: f64,
    /// Climb speed, metres per second.
    pub climb_mps: f64,
    /// Descent speed, metres per second.
    pub descent_mps: f64,
    /// The air it flies in: `None` in calm air (every leg at `speed_mps`).
    pub wind: Option<Airflow>,
    /// The strongest wind it may fly in, m/s (`None`: no limit but the floor).
    pub max_wind_mps: Option<f64>,
    /// Endurance per battery, seconds (`None`: unlimited).
    pub endurance_s: Option<f64>,
    /// Flight time a sortie may use, seconds: `(1 − reserve) × endurance`,
    /// or +∞ without an endurance.
    pub usable_s: f64,
    /// Its batteries (`None`: swaps never wait for one to charge).
    pub batteries: Option<Batteries>,
}

impl Uav {
    /// Flight time of a sortie: `distance / speed + hover × cells`, seconds.
    pub fn flight_time_s(&self, distance_m: f64, cells: usize) -> f64 {
        distance_m / self.speed_mps + self.hover_s * cells as f64
    }

    /// The hover at a cell that asks for `own` seconds itself (a point's
    /// `hover_s`, replacing the UAV's), else the UAV's, seconds.
    pub fn hover_at_s(&self, own: Option<f64>) -> f64 {
        own.unwrap_or(self.hover_s)
    }

    /// The flight time of `distance_m` over `cells` of `grid`: the
    /// distance at the UAV's speed, and each cell's hover (its own where it
    /// asks for one; [`Uav::flight_time_s`] exactly where none does).
    pub fn flight_time_over_s(&self, grid: &crate::grid::Grid, distance_m: f64, cells: &[CellId]) -> f64 {
        if !grid.has_own_hovers() {
            return self.flight_time_s(distance_m, cells.len());
        }
        distance_m / self.speed_mps + cells.iter().map(|&c| self.hover_at_s(grid.own_hover_s(c))).sum::<f64>()
    }

    /// Seconds to fly straight from `a` to `b`: at its airspeed in calm
    /// air, else at the ground speed of the wind triangle ([`crate::wind`]).
    pub fn straight_s(&self, a: DVec2, b: DVec2) -> f64 {
        match &self.wind {
            None => a.distance(b) / self.speed_mps,
            Some(air) => air.leg_s(a, b),
        }
    }

    /// Seconds to fly the leg from cell `a` to cell `b` of `grid`, around
    /// no-fly zones where the straight leg would cross one.
    pub fn leg_s(&self, grid: &crate::grid::Grid, a: CellId, b: CellId) -> f64 {
        let Some(air) = &self.wind else { return grid.distance_m(a, b) / self.speed_mps };
        if grid.area().is_none() {
            return air.leg_s(grid.point(a), grid.point(b));
        }
        let mut at = grid.point(a);
        let mut time = 0.0;
        for bend in grid.leg_bends(a, b) {
            time += air.leg_s(at, bend);
            at = bend;
        }
        time + air.leg_s(at, grid.point(b))
    }

    /// Flight time of the closed sortie `sortie` (its base first) of flown
    /// length `distance_m`: [`Uav::flight_time_over_s`] in calm air, else
    /// every leg at its ground speed plus the hovers.
    pub fn sortie_time_s(&self, grid: &crate::grid::Grid, sortie: &[CellId], distance_m: f64) -> f64 {
        let cells = sortie.get(1..).unwrap_or_default();
        if self.wind.is_none() {
            return self.flight_time_over_s(grid, distance_m, cells);
        }
        let n = sortie.len();
        let legs: f64 =
            if n < 2 { 0.0 } else { (0..n).map(|k| self.leg_s(grid, sortie[k], sortie[(k + 1) % n])).sum() };
        legs + cells.iter().map(|&c| self.hover_at_s(grid.own_hover_s(c))).sum::<f64>()
    }

    /// The same UAV in calm air.
    #[must_use]
    pub fn calm(&self) -> Uav {
        Uav { wind: None, ..self.clone() }
    }

    /// The stretch of the plane under which its closed tours' lengths are
    /// proportional to their flight times ([`crate::wind`]); `None` in calm air.
    pub fn stretch(&self) -> Option<Stretch> {
        self.wind.as_ref().map(Airflow::stretch)
    }

    /// The UAV as the lower bounds see it: in calm air at the speed no
    /// closed tour beats per metre in its wind, `√(V² − |w|²)` (itself in
    /// calm air).
    #[must_use]
    pub fn bounding(&self) -> Uav {
        match &self.wind {
            None => self.clone(),
            Some(air) => Uav { speed_mps: air.crosswind_speed_mps(), wind: None, ..self.clone() },
        }
    }

    /// Seconds a metre of closed tour typically takes: `1/V` in calm air;
    /// in a wind the mean over all directions of the symmetric leg cost
    /// `√(V² − w_c²) / (V² − |w|²)` ([`crate::wind`]), for estimates made
    /// before a tour is measured.
    pub fn typical_s_per_m(&self) -> f64 {
        match &self.wind {
            None => 1.0 / self.speed_mps,
            Some(air) => air.mean_s_per_m(),
        }
    }

    /// Seconds for `metres` of closed tour ([`Uav::typical_s_per_m`]; in calm air exactly `metres / speed`).
    pub fn typical_s(&self, metres: f64) -> f64 {
        match &self.wind {
            None => metres / self.speed_mps,
            Some(_) => metres * self.typical_s_per_m(),
        }
    }

    /// Seconds a metre of closed tour takes at most (the slowest, along the
    /// wind: `V / (V² − |w|²)`), for the estimates that know no direction.
    pub fn worst_s_per_m(&self) -> f64 {
        match &self.wind {
            None => 1.0 / self.speed_mps,
            Some(air) => {
                let s = air.crosswind_speed_mps();
                air.airspeed_mps / (s * s)
            }
        }
    }

    /// Time spent climbing `climb_m` and descending `descent_m`, seconds
    /// (on top of the horizontal flight: a conservative estimate).
    pub fn vertical_s(&self, climb_m: f64, descent_m: f64) -> f64 {
        climb_m / self.climb_mps + descent_m / self.descent_mps
    }

    /// Whether a sortie to a single cell `distance_m` from the sink (and
    /// back) fits the usable endurance (in a wind, out and back along it,
    /// the slowest way: [`Uav::reaches_from`] knows the way).
    pub fn reaches(&self, distance_m: f64) -> bool {
        fits(self.round_trip_s(distance_m, self.hover_s), self.usable_s)
    }

    /// Whether a sortie from `home` to `cell` alone (`distance_m` flown
    /// away) fits the usable endurance: [`Uav::reaches`] in calm air, in a
    /// wind each way at its own ground speed.
    pub fn reaches_from(&self, grid: &crate::grid::Grid, (home, cell): (CellId, CellId), distance_m: f64) -> bool {
        if self.wind.is_none() {
            return self.reaches(distance_m);
        }
        fits(self.out_and_back_s(grid, (home, cell), distance_m), self.usable_s)
    }

    /// Whether a sortie from `home` to `cell` alone fits the usable
    /// endurance, with `cell`'s own hover where it asks for one (in a wind
    /// the same as [`Uav::reaches_from`]).
    pub fn reaches_cell(&self, grid: &crate::grid::Grid, (home, cell): (CellId, CellId), distance_m: f64) -> bool {
        fits(self.out_and_back_s(grid, (home, cell), distance_m), self.usable_s)
    }

    /// Out from `home` to `cell` (`distance_m` away, flown), its hover, and
    /// back: exact in a wind too, each way at its own ground speed.
    pub fn out_and_back_s(&self, grid: &crate::grid::Grid, (home, cell): (CellId, CellId), distance_m: f64) -> f64 {
        if self.wind.is_none() {
            return self.flight_time_over_s(grid, 2.0 * distance_m, &[cell]);
        }
        self.leg_s(grid, home, cell) + self.leg_s(grid, cell, home) + self.hover_at_s(grid.own_hover_s(cell))
    }

    /// Out to a cell `distance_m` away, `hover_s` there, and back: in calm
    /// air [`Uav::flight_time_s`], in a wind along it (the slowest way).
    pub fn round_trip_s(&self, distance_m: f64, hover_s: f64) -> f64 {
        if self.wind.is_none() {
            return 2.0 * distance_m / self.speed_mps + hover_s;
        }
        2.0 * distance_m * self.worst_s_per_m() + hover_s
    }

    /// Whether the UAV flies battery-bound sorties.
    pub fn limited(&self) -> bool {
        self.usable_s.is_finite()
    }
}

/// Whether a flight of `time_s` fits `usable_s` (with a relative tolerance
/// of 1e-9 for rounding).
pub fn fits(time_s: f64, usable_s: f64) -> bool {
    time_s <= usable_s * (1.0 + 1e-9)
}

impl Fleet {
    /// Whether any UAV has an endurance (the plan has battery-bound sorties).
    pub fn has_endurance(&self) -> bool {
        if self.uavs.is_empty() {
            self.endurance_s.is_some()
        } else {
            self.uavs.iter().any(|u| u.endurance_s.is_some())
        }
    }

    /// Checks the fleet and gives its `count` UAVs (a uniform fleet flies
    /// `mission`'s speed and hover time).
    pub fn resolve(&self, count: usize, mission: &Mission) -> Result<Vec<Uav>, PlanError> {
        limits::check("turnaround_s", self.turnaround_s, &limits::TURNAROUND_S, " s")?;
        limits::check("reserve", self.reserve, &limits::RESERVE, "")?;
        let usable = |endurance: Option<f64>| endurance.map_or(f64::INFINITY, |e| e * (1.0 - self.reserve));
        if let Some(w) = &mission.wind {
            w.validate()?;
        }
        let wind = mission.wind.filter(|w| !w.is_calm());
        let air =
            |speed_mps: f64| wind.map(|w| Airflow::new(speed_mps, w.local(mission.heading_deg), mission.heading_deg));
        if self.uavs.is_empty() {
            if let Some(e) = self.endurance_s {
                limits::check("endurance_s", e, &limits::ENDURANCE_S, " s")?;
            }
            if let Some(b) = &self.batteries {
                b.validate()?;
            }
            if let Some(m) = self.max_wind_mps {
                limits::check("max_wind_mps", m, &limits::MAX_WIND_MPS, " m/s")?;
            }
            if let Some(reason) = wind.and_then(|w| w.refusal(mission.speed_mps, self.max_wind_mps)) {
                return Err(PlanError::Wind(format!("the fleet ({} m/s): {reason}", mission.speed_mps)));
            }
            return Ok((0..count)
                .map(|k| Uav {
                    name: format!("UAV {k}"),
                    speed_mps: mission.speed_mps,
                    hover_s: mission.hover_s,
                    climb_mps: mission.climb_mps,
                    descent_mps: mission.descent_mps,
                    wind: air(mission.speed_mps),
                    max_wind_mps: self.max_wind_mps,
                    endurance_s: self.endurance_s,
                    usable_s: usable(self.endurance_s),
                    batteries: self.batteries,
                })
                .collect());
        }
        if self.batteries.is_some() {
            let reason = "batteries is the uniform fleet's; give each listed UAV its batteries";
            return Err(PlanError::Fleet(reason.into()));
        }
        if self.endurance_s.is_some() {
            let reason = "endurance_s is the uniform fleet's; give each listed UAV its endurance_s";
            return Err(PlanError::Fleet(reason.into()));
        }
        if self.max_wind_mps.is_some() {
            let reason = "max_wind_mps is the uniform fleet's; give each listed UAV its max_wind_mps";
            return Err(PlanError::Fleet(reason.into()));
        }
        if self.uavs.len() != count {
            return Err(PlanError::InvalidUavCount {
                uavs: count,
                reason: format!("the fleet lists {} UAVs", self.uavs.len()),
            });
        }
        self.uavs
            .iter()
            .enumerate()
            .map(|(k, t)| {
                t.validate().map_err(|e| PlanError::Fleet(format!("UAV {k} ({}): {}", t.name, detail(e))))?;
                if let Some(reason) = wind.and_then(|w| w.refusal(t.speed_mps, t.max_wind_mps)) {
                    return Err(PlanError::Wind(format!("UAV {k} ({}): {reason}", t.name)));
                }
                Ok(Uav {
                    name: t.name.clone(),
                    speed_mps: t.speed_mps,
                    hover_s: t.hover_s,
                    climb_mps: t.climb_mps,
                    descent_mps: t.descent_mps,
                    wind: air(t.speed_mps),
                    max_wind_mps: t.max_wind_mps,
                    endurance_s: t.endurance_s,
                    usable_s: usable(t.endurance_s),
                    batteries: t.batteries,
                })
            })
            .collect()
    }
}

impl UavType {
    /// Checks name, speed, hover time and endurance, naming the first one wrong.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.name.trim().is_empty() {
            return Err(PlanError::Fleet("name: must not be empty".into()));
        }
        if self.name.chars().count() > MAX_NAME_CHARS {
            return Err(PlanError::Fleet(format!("name: longer than {MAX_NAME_CHARS} characters")));
        }
        limits::check("speed_mps", self.speed_mps, &limits::SPEED_MPS, " m/s")?;
        limits::check("hover_s", self.hover_s, &limits::HOVER_S, " s")?;
        limits::check("climb_mps", self.climb_mps, &limits::VERTICAL_MPS, " m/s")?;
        limits::check("descent_mps", self.descent_mps, &limits::VERTICAL_MPS, " m/s")?;
        if let Some(m) = self.max_wind_mps {
            limits::check("max_wind_mps", m, &limits::MAX_WIND_MPS, " m/s")?;
        }
        if let Some(e) = self.endurance_s {
            limits::check("endurance_s", e, &limits::ENDURANCE_S, " s")?;
        }
        if let Some(b) = &self.batteries {
            b.validate()?;
        }
        Ok(())
    }

    /// A few common UAV types, for the fleet table.
    pub fn presets() -> Vec<UavType> {
        let preset = |name: &str, speed_mps, hover_s, endurance_s, max_wind_mps| UavType {
            name: name.into(),
            speed_mps,
            hover_s,
            max_wind_mps: Some(max_wind_mps),
            endurance_s: Some(endurance_s),
            climb_mps: default_climb(),
            descent_mps: default_descent(),
            base: None,
            batteries: None,
        };
        vec![
            preset("Quadrotor, 25 min", 10.0, 5.0, 1500.0, 10.0),
            preset("Long-range quadrotor, 40 min", 12.0, 5.0, 2400.0, 12.0),
            preset("Hexacopter, 18 min", 8.0, 5.0, 1080.0, 8.0),
            preset("VTOL fixed-wing, 90 min", 20.0, 0.0, 5400.0, 15.0),
        ]
    }
}

/// What is wrong, without the "invalid fleet" of an error about a fleet.
fn detail(e: PlanError) -> String {
    match e {
        PlanError::Fleet(inner) => inner,
        other => other.to_string(),
    }
}

/// Parses a fleet file: a JSON list of `{ "name", "speed_mps", "hover_s",
/// "endurance_s" }`, one per UAV (`endurance_s` may be `null` or left out:
/// unlimited). Unknown fields, an empty list and out-of-range values are
/// errors naming the entry.
pub fn parse_fleet(text: &str) -> Result<Vec<UavType>, PlanError> {
    let uavs: Vec<UavType> = serde_json::from_str(text)
        .map_err(|e| PlanError::Fleet(format!("line {}, column {}: {e}", e.line(), e.column())))?;
    if uavs.is_empty() {
        return Err(PlanError::Fleet("the fleet is empty (list at least one UAV)".into()));
    }
    if uavs.len() > limits::MAX_UAVS {
        return Err(PlanError::Fleet(format!("{} UAVs, more than the limit of {}", uavs.len(), limits::MAX_UAVS)));
    }
    for (k, t) in uavs.iter().enumerate() {
        t.validate().map_err(|e| PlanError::Fleet(format!("UAV {k}: {}", detail(e))))?;
    }
    Ok(uavs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fleet_file_is_read_and_bad_ones_are_refused_by_name() {
        let ok = r#"[{"name":"fast","speed_mps":15,"hover_s":2,"endurance_s":1800},
                     {"name":"slow","speed_mps":6,"hover_s":5}]"#;
        let uavs = parse_fleet(ok).unwrap();
        assert_eq!(uavs.len(), 2);
        assert_eq!(uavs[1].endurance_s, None);
        let msg = |t: &str| parse_fleet(t).unwrap_err().to_string();
        assert!(msg("[]").contains("empty"), "{}", msg("[]"));
        assert!(msg(r#"[{"name":"a","speed_mps":1,"hover_s":1,"colour":3}]"#).contains("unknown field `colour`"));
        assert!(msg(r#"[{"name":"a","speed_mps":0,"hover_s":1}]"#).contains("speed_mps"));
        assert!(msg(r#"[{"name":"a","speed_mps":5,"hover_s":1,"endurance_s":-3}]"#).contains("endurance_s"));
        assert!(msg(r#"[{"name":" ","speed_mps":5,"hover_s":1}]"#).contains("name"));
        assert!(msg("[{").contains("line 1"));
    }

    #[test]
    fn resolving_checks_counts_and_ranges() {
        let mission = Mission::default();
        let uniform = Fleet { endurance_s: Some(300.0), ..Fleet::default() };
        let uavs = uniform.resolve(3, &mission).unwrap();
        assert_eq!(uavs.len(), 3);
        assert!((uavs[0].usable_s - 240.0).abs() < 1e-9);
        assert!(Fleet::default().resolve(2, &mission).unwrap().iter().all(|u| !u.limited()));
        let bad = Fleet { endurance_s: Some(f64::NAN), ..Fleet::default() };
        assert!(bad.resolve(1, &mission).is_err());
        let bad = Fleet { reserve: 1.0, ..Fleet::default() };
        assert!(bad.resolve(1, &mission).unwrap_err().to_string().contains("reserve"));
        let mixed = Fleet { uavs: UavType::presets(), ..Fleet::default() };
        assert!(mixed.resolve(4, &mission).is_ok());
        assert!(mixed.resolve(3, &mission).unwrap_err().to_string().contains("lists 4"));
    }
}
