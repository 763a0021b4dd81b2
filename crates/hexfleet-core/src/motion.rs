//! The mission at any moment: where each UAV is, which cells are flown,
//! how much of its battery the sortie in progress has used.
//!
//! A UAV follows its sorties' waypoints ([`Waypoints::every_sortie`]: the
//! turn points around no-fly zones and the climb points over terrain
//! included) at its speed, hovering over each cell for its hover time,
//! from each sortie's take-off in the plan's [`crate::schedule`]. A cell
//! counts as flown once its hover is over. Between two sorties and before
//! the first a UAV is at its base; a lost UAV stays where it was lost.

use glam::DVec2;

use crate::cells::CellId;
use crate::export::ExportError;
use crate::export::Waypoints;
use crate::plan::Plan;
use crate::schedule::Schedule;

/// One point of a sortie's track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Where, local metres.
    pub at: DVec2,
    /// Arrival, seconds from the sortie's take-off.
    pub arrive_s: f64,
    /// Departure (after the hover over a cell), seconds from take-off.
    pub leave_s: f64,
    /// The cell flown here (`None` at the base and at turn or climb points).
    pub cell: Option<CellId>,
}

/// What a UAV is doing at a moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activity {
    /// On the ground at its base: before its first sortie or between two
    /// (sortie: the next one, 0-based).
    Waiting {
        /// The next sortie.
        next: usize,
    },
    /// In the air on sortie `sortie` (0-based), flying or hovering.
    Flying {
        /// The sortie.
        sortie: usize,
        /// The cell it hovers over, if it hovers.
        hovering: Option<CellId>,
    },
    /// Back at its base after its last sortie.
    Done,
    /// Lost (at the position where it was lost).
    Lost,
}

/// One UAV at a moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UavState {
    /// Where it is, local metres.
    pub at: DVec2,
    /// What it does.
    pub activity: Activity,
    /// Seconds the sortie in progress has flown (0 on the ground).
    pub flown_s: f64,
    /// That as a share of the UAV's endurance (0 without one).
    pub battery_used: f64,
    /// Cells it has flown so far, in all its sorties.
    pub cells_flown: usize,
}

/// The whole mission at a moment.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionState {
    /// The moment, seconds from the mission's start.
    pub t_s: f64,
    /// Every UAV.
    pub uavs: Vec<UavState>,
    /// Cells flown by then.
    pub cells_flown: usize,
}

/// A plan's tracks in time, ready to be asked about any moment.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Per UAV, per sortie, its track.
    tracks: Vec<Vec<Vec<TrackPoint>>>,
    /// The plan's schedule.
    schedule: Schedule,
    /// Each UAV's base, local metres.
    homes: Vec<DVec2>,
    /// Each UAV's endurance, seconds (`None`: unlimited).
    endurance_s: Vec<Option<f64>>,
    /// When each cell is flown (its hover over), seconds from the start;
    /// +∞ for a cell never flown (a base's).
    visit_s: Vec<f64>,
    /// Which UAV flies each cell.
    visitor: Vec<Option<usize>>,
    /// When and where each lost UAV was lost (seconds, local metres).
    lost_at: Vec<Option<(f64, DVec2)>>,
}

/// The sortie of each UAV a re-plan called back, from the moment on: from
/// where it was then straight to its base, landing when the schedule says
/// (its file's waypoints go on from its last cell flown, the way a
/// resumed mission is flown; in the air it turned home where it was).
fn turn_back(tracks: &mut [Vec<Vec<TrackPoint>>], plan: &Plan) {
    let Some(replanned) = &plan.replan else { return };
    for event in &replanned.events {
        let crate::events::Event::Back { uav, at_s, x_m, y_m } = *event else { continue };
        let slots = plan.schedule.uavs.get(uav).map_or(&[][..], Vec::as_slice);
        let Some(k) = slots.iter().rposition(|s| s.takeoff_s <= at_s && at_s <= s.landing_s) else { continue };
        let Some(track) = tracks.get_mut(uav).and_then(|l| l.get_mut(k)) else { continue };
        let Some(home) = track.pop().map(|p| p.at) else { continue };
        let (e, land) = (at_s - slots[k].takeoff_s, slots[k].landing_s - slots[k].takeoff_s);
        track.retain(|p| p.arrive_s <= e);
        for p in track.iter_mut() {
            p.leave_s = p.leave_s.min(e);
        }
        track.push(TrackPoint { at: DVec2::new(x_m, y_m), arrive_s: e, leave_s: e, cell: None });
        track.push(TrackPoint { at: home, arrive_s: land, leave_s: land, cell: None });
    }
}

impl Motion {
    /// The tracks of `plan` (checked first, as an export is).
    pub fn new(plan: &Plan) -> Result<Motion, ExportError> {
        let w = Waypoints::every_sortie(plan)?;
        let uavs = plan.sorties.len();
        let mut tracks: Vec<Vec<Vec<TrackPoint>>> = vec![Vec::new(); uavs];
        for f in &w.flights {
            let last = f.waypoints.len().saturating_sub(1);
            let track = f
                .waypoints
                .iter()
                .enumerate()
                .map(|(i, wp)| {
                    let cell = (i > 0 && i < last && !wp.detour).then_some(wp.cell);
                    let hover = if cell.is_some() { wp.hover_s } else { 0.0 };
                    TrackPoint { at: wp.local_m, arrive_s: wp.eta_s, leave_s: wp.eta_s + hover, cell }
                })
                .collect();
            if let Some(list) = tracks.get_mut(f.uav) {
                list.push(track);
            }
        }
        turn_back(&mut tracks, plan);
        let flown = plan.flown()?;
        let fleet = flown.fleet.resolve(flown.uavs, &plan.scenario.mission).map_err(crate::LoadError::from)?;
        let mut homes = vec![DVec2::ZERO; uavs];
        for b in &plan.bases {
            for &u in &b.uavs {
                if let Some(h) = homes.get_mut(u) {
                    *h = b.point();
                }
            }
        }
        let mut visit_s = vec![f64::INFINITY; plan.cells.len()];
        let mut visitor = vec![None; plan.cells.len()];
        for (u, list) in tracks.iter().enumerate() {
            for (k, track) in list.iter().enumerate() {
                let Some(slot) = plan.schedule.uavs.get(u).and_then(|s| s.get(k)) else { continue };
                for p in track {
                    let Some(c) = p.cell else { continue };
                    let t = slot.takeoff_s + p.leave_s;
                    // A lost UAV's cut sortie holds the cells it flew.
                    let t = if slot.lost { t.min(slot.landing_s) } else { t };
                    if let (Some(v), Some(who)) = (visit_s.get_mut(c as usize), visitor.get_mut(c as usize)) {
                        *v = t;
                        *who = Some(u);
                    }
                }
            }
        }
        let mut lost_at = vec![None; uavs];
        for (u, t, at) in plan.replan.as_ref().map(crate::events::Replanned::lost).unwrap_or_default() {
            if let Some(slot) = lost_at.get_mut(u) {
                *slot = Some((t, DVec2::new(at[0], at[1])));
            }
        }
        Ok(Motion {
            lost_at,
            tracks,
            schedule: plan.schedule.clone(),
            homes,
            endurance_s: fleet.iter().map(|u| u.endurance_s).collect(),
            visit_s,
            visitor,
        })
    }

    /// When each cell is flown, seconds from the start (+∞: never).
    pub fn visit_s(&self) -> &[f64] {
        &self.visit_s
    }

    /// Which UAV flies each cell.
    pub fn visitor(&self) -> &[Option<usize>] {
        &self.visitor
    }

    /// The track of UAV `u`'s sortie `k` (empty for none), times from its take-off.
    pub fn track(&self, u: usize, k: usize) -> &[TrackPoint] {
        self.tracks.get(u).and_then(|l| l.get(k)).map_or(&[], Vec::as_slice)
    }

    /// The schedule the tracks follow.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The first take-off and the last landing, seconds.
    pub fn span_s(&self) -> (f64, f64) {
        let start =
            self.schedule.uavs.iter().filter_map(|s| s.first()).map(|s| s.takeoff_s).fold(f64::INFINITY, f64::min);
        (if start.is_finite() { start.min(0.0) } else { 0.0 }, self.schedule.makespan_s())
    }

    /// Whether cell `cell` is flown by `t_s`.
    pub fn flown(&self, cell: CellId, t_s: f64) -> bool {
        self.visit_s.get(cell as usize).is_some_and(|&v| v <= t_s)
    }

    /// Every UAV at `t_s` (seconds from the mission's start).
    pub fn at(&self, t_s: f64) -> MissionState {
        let uavs: Vec<UavState> = (0..self.tracks.len()).map(|u| self.uav_at(u, t_s)).collect();
        let cells_flown = uavs.iter().map(|u| u.cells_flown).sum();
        MissionState { t_s, uavs, cells_flown }
    }

    /// UAV `u` at `t_s`.
    pub fn uav_at(&self, u: usize, t_s: f64) -> UavState {
        let home = self.homes.get(u).copied().unwrap_or_default();
        let slots = self.schedule.uavs.get(u).map_or(&[][..], Vec::as_slice);
        let tracks = self.tracks.get(u).map_or(&[][..], Vec::as_slice);
        let endurance = self.endurance_s.get(u).copied().flatten();
        let cells_flown = tracks
            .iter()
            .zip(slots)
            .map(|(track, slot)| track.iter().filter(|p| p.cell.is_some() && flown_in(slot, p, t_s)).count())
            .sum();
        // The last sortie that has taken off by t.
        let started = slots.partition_point(|s| s.takeoff_s <= t_s);
        let state = |at, activity, flown_s: f64| UavState {
            at,
            activity,
            flown_s,
            battery_used: endurance.map_or(0.0, |e| flown_s / e),
            cells_flown,
        };
        // Lost (also on the ground, or before its sortie's first cell: then
        // no sortie of its records the loss).
        if let Some((when, at)) = self.lost_at.get(u).copied().flatten()
            && t_s >= when
        {
            return state(at, Activity::Lost, 0.0);
        }
        if started == 0 {
            return state(home, Activity::Waiting { next: 0 }, 0.0);
        }
        let k = started - 1;
        let slot = &slots[k];
        let track = tracks.get(k).map_or(&[][..], Vec::as_slice);
        if slot.lost && t_s >= slot.landing_s {
            return state(position(track, slot.landing_s - slot.takeoff_s).0, Activity::Lost, 0.0);
        }
        if t_s >= slot.landing_s {
            let activity = if started < slots.len() { Activity::Waiting { next: started } } else { Activity::Done };
            return state(home, activity, 0.0);
        }
        let elapsed = t_s - slot.takeoff_s;
        let (at, hovering) = position(track, elapsed);
        state(at, Activity::Flying { sortie: k, hovering }, elapsed)
    }
}

/// Whether the cell at `p` of the sortie flown in `slot` is flown by `t_s`
/// (a lost UAV's cells only up to its loss).
fn flown_in(slot: &crate::schedule::SortieSlot, p: &TrackPoint, t_s: f64) -> bool {
    let done = slot.takeoff_s + p.leave_s;
    done <= t_s && (!slot.lost || done <= slot.landing_s)
}

/// Where a track is `elapsed` seconds after take-off, and the cell it
/// hovers over then (the landing point once past the end).
fn position(track: &[TrackPoint], elapsed: f64) -> (DVec2, Option<CellId>) {
    let Some(first) = track.first() else { return (DVec2::ZERO, None) };
    // The first point not yet left.
    let i = track.partition_point(|p| p.leave_s <= elapsed);
    let Some(p) = track.get(i) else { return (track.last().map_or(first.at, |p| p.at), None) };
    if elapsed >= p.arrive_s || i == 0 {
        return (p.at, p.cell.filter(|_| elapsed >= p.arrive_s));
    }
    let q = &track[i - 1];
    let span = p.arrive_s - q.leave_s;
    let f = if span > 0.0 { ((elapsed - q.leave_s) / span).clamp(0.0, 1.0) } else { 1.0 };
    (q.at.lerp(p.at, f), None)
}
