//! The mission in time: when each UAV takes off and lands for each of its
//! sorties.
//!
//! Three rules hold a sortie back beyond the turnaround after the UAV's
//! last landing:
//!
//! - **Pads** ([`Pads`]): at a base with pads, each take-off and each
//!   landing holds one pad for the pad interval; a UAV only takes off when
//!   a pad is free for its take-off *and* one will be free when it lands
//!   (it cannot wait in the air: its endurance is counted).
//! - **Batteries** ([`Batteries`]): a sortie flies on the UAV's battery
//!   that is charged first (lowest number on a tie); a battery is charged
//!   `charge_s` after the landing of the sortie it flew.
//! - **Not before**: no sortie of a re-plan takes off before the moment it
//!   was made.
//!
//! The schedule is built sortie by sortie, always the pending one that is
//! ready first (ties: the lowest UAV), each at the earliest moment these
//! rules allow given the ones placed before it. Without pads and with
//! unlimited batteries every UAV flies its sorties back to back with a
//! turnaround between them, from the mission's start: the mission times
//! of the metrics.

use serde::{Deserialize, Serialize};

use crate::base::Pads;
use crate::fleet::Uav;
use crate::metrics::{FleetMetrics, jain};
use crate::scenario::Prepared;

/// Times within this many seconds count as equal.
const EPS_S: f64 = 1e-9;

/// When one sortie flies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SortieSlot {
    /// Take-off, seconds from the mission's start.
    pub takeoff_s: f64,
    /// Landing, seconds from the mission's start (for a UAV lost in this
    /// sortie: the moment it was lost).
    pub landing_s: f64,
    /// The pad it takes off from (`None` at a base without pads).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub takeoff_pad: Option<u32>,
    /// The pad it lands on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub landing_pad: Option<u32>,
    /// The battery it flies on (`None` with unlimited batteries).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery: Option<u32>,
    /// Seconds it waited on the ground beyond the turnaround (for a pad
    /// or a charged battery).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wait_s: f64,
    /// The UAV was lost in this sortie (at `landing_s`): it never lands.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub lost: bool,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Every UAV's sorties in time.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Schedule {
    /// Per UAV, one slot per sortie, in flying order.
    pub uavs: Vec<Vec<SortieSlot>>,
}

impl Schedule {
    /// The last landing (or loss) of the fleet, seconds from the start.
    pub fn makespan_s(&self) -> f64 {
        self.uavs.iter().filter_map(|s| s.last()).map(|s| s.landing_s).fold(0.0, f64::max)
    }

    /// The last landing (or loss) of UAV `uav` (0 for one that never flies).
    pub fn end_s(&self, uav: usize) -> f64 {
        self.uavs.get(uav).and_then(|s| s.last()).map_or(0.0, |s| s.landing_s)
    }

    /// Seconds UAV `uav` waited for pads and batteries in all.
    pub fn wait_s(&self, uav: usize) -> f64 {
        self.uavs.get(uav).map_or(0.0, |s| s.iter().map(|x| x.wait_s).sum())
    }

    /// Every take-off and landing in time order: `(time, uav, sortie,
    /// landing?)`, ties by UAV, then sortie, take-offs first.
    pub fn events(&self) -> Vec<(f64, usize, usize, bool)> {
        let mut events: Vec<(f64, usize, usize, bool)> = Vec::new();
        for (u, list) in self.uavs.iter().enumerate() {
            for (k, s) in list.iter().enumerate() {
                events.push((s.takeoff_s, u, k, false));
                if !s.lost {
                    events.push((s.landing_s, u, k, true));
                }
            }
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)).then(a.3.cmp(&b.3)));
        events
    }
}

/// What a schedule is made from.
#[derive(Debug, Clone, Copy)]
pub struct Demand<'a> {
    /// Per UAV, the flight time of each of its sorties, seconds.
    pub flights: &'a [Vec<f64>],
    /// Per UAV, the index of its base in `pads`.
    pub base_of: &'a [usize],
    /// Per base, its pads (`None`: unlimited).
    pub pads: &'a [Option<Pads>],
    /// The UAVs (their batteries).
    pub uavs: &'a [Uav],
    /// Time on the ground between two sorties of a UAV, seconds.
    pub turnaround_s: f64,
    /// Per UAV, the slots of its first sorties, already fixed (a re-plan's
    /// flown part): kept as they are, their pads and batteries taken.
    /// Empty: nothing fixed.
    pub fixed: &'a [Vec<SortieSlot>],
    /// No sortie that is not fixed takes off before this, seconds.
    pub not_before_s: f64,
}

/// The reservations of one pad: the starts of its movements, ascending
/// (each holds the pad for the interval).
#[derive(Debug, Clone, Default)]
struct Pad {
    starts: Vec<f64>,
}

impl Pad {
    /// Whether a movement at `t` keeps `interval_s` from every other.
    fn free(&self, t: f64, interval_s: f64) -> bool {
        if interval_s <= 0.0 {
            return true;
        }
        let i = self.starts.partition_point(|&a| a <= t - interval_s + EPS_S);
        self.starts.get(i).is_none_or(|&a| a >= t + interval_s - EPS_S)
    }

    fn take(&mut self, t: f64) {
        let i = self.starts.partition_point(|&a| a <= t);
        self.starts.insert(i, t);
    }
}

/// One base's pads.
#[derive(Debug, Clone)]
struct Base {
    interval_s: f64,
    pads: Vec<Pad>,
    /// Every movement's start on any pad, ascending (the candidates).
    all: Vec<f64>,
}

impl Base {
    fn new(pads: Pads) -> Base {
        Base { interval_s: pads.interval_s, pads: vec![Pad::default(); pads.count as usize], all: Vec::new() }
    }

    /// The lowest pad free for a movement at `t`.
    fn free_pad(&self, t: f64) -> Option<usize> {
        (0..self.pads.len()).find(|&p| self.pads[p].free(t, self.interval_s))
    }

    fn take(&mut self, pad: usize, t: f64) {
        if let Some(p) = self.pads.get_mut(pad) {
            p.take(t);
        }
        let i = self.all.partition_point(|&a| a <= t);
        self.all.insert(i, t);
    }

    /// The earliest take-off at or after `ready` for a flight of
    /// `flight_s`: its time and the take-off and landing pads. (A UAV's own
    /// take-off and landing may share a pad within the interval: it is the
    /// one UAV on it.)
    fn earliest(&self, ready: f64, flight_s: f64) -> (f64, usize, usize) {
        let step = self.interval_s;
        // A feasible take-off is `ready`, or just after a movement's
        // interval ends, at take-off or at landing.
        let from = self.all.partition_point(|&a| a + step < ready);
        let mut candidates: Vec<f64> = vec![ready];
        for &a in &self.all[from..] {
            for t in [a + step, a + step - flight_s] {
                if t >= ready {
                    candidates.push(t);
                }
            }
        }
        candidates.sort_by(f64::total_cmp);
        for t in candidates {
            if let (Some(up), Some(down)) = (self.free_pad(t), self.free_pad(t + flight_s)) {
                return (t, up, down);
            }
        }
        // One interval past the last movement every pad is free (not
        // reached: that moment is among the candidates).
        (self.all.last().map_or(ready, |&a| (a + step).max(ready)), 0, 0)
    }
}

/// The schedule of `demand`: each sortie at the earliest moment the rules
/// allow (see the module's notes).
pub fn schedule(demand: &Demand<'_>) -> Schedule {
    let n = demand.flights.len();
    let mut bases: Vec<Option<Base>> = demand.pads.iter().map(|p| p.map(Base::new)).collect();
    let base_of = |u: usize| demand.base_of.get(u).copied().unwrap_or(0);
    let mut out: Vec<Vec<SortieSlot>> = (0..n).map(|u| demand.fixed.get(u).cloned().unwrap_or_default()).collect();
    // Per UAV: when each battery is charged, and when its next sortie is ready.
    let mut charged: Vec<Vec<f64>> = (0..n)
        .map(|u| {
            let count = demand.uavs.get(u).and_then(|v| v.batteries).map_or(0, |b| b.count as usize);
            vec![0.0; count]
        })
        .collect();
    let mut ready: Vec<Option<f64>> = vec![Some(0.0); n];
    for (u, list) in out.iter().enumerate() {
        let charge_s = demand.uavs.get(u).and_then(|v| v.batteries).map_or(0.0, |b| b.charge_s);
        for slot in list {
            if let Some(Some(base)) = bases.get_mut(base_of(u)) {
                if let Some(p) = slot.takeoff_pad {
                    base.take(p as usize, slot.takeoff_s);
                }
                if let (Some(p), false) = (slot.landing_pad, slot.lost) {
                    base.take(p as usize, slot.landing_s);
                }
            }
            if let Some(b) = slot.battery.and_then(|b| charged[u].get_mut(b as usize)) {
                *b = slot.landing_s + charge_s;
            }
        }
        ready[u] = match list.last() {
            Some(last) if last.lost => None,
            Some(last) => Some(last.landing_s + demand.turnaround_s),
            None => Some(0.0),
        };
    }
    for r in ready.iter_mut().flatten() {
        *r = r.max(demand.not_before_s);
    }
    loop {
        // The pending sortie that is ready first.
        let next = (0..n)
            .filter(|&u| out[u].len() < demand.flights[u].len())
            .filter_map(|u| ready[u].map(|r| (r, u)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((ready_s, u)) = next else { break };
        let flight_s = demand.flights[u][out[u].len()];
        let battery = (0..charged[u].len()).min_by(|&a, &b| charged[u][a].total_cmp(&charged[u][b]).then(a.cmp(&b)));
        let earliest = battery.map_or(ready_s, |b| ready_s.max(charged[u][b]));
        let (takeoff_s, takeoff_pad, landing_pad) = match bases.get_mut(base_of(u)) {
            Some(Some(base)) => {
                let (t, up, down) = base.earliest(earliest, flight_s);
                base.take(up, t);
                base.take(down, t + flight_s);
                (t, Some(up as u32), Some(down as u32))
            }
            _ => (earliest, None, None),
        };
        let landing_s = takeoff_s + flight_s;
        if let Some(b) = battery {
            let charge_s = demand.uavs.get(u).and_then(|v| v.batteries).map_or(0.0, |x| x.charge_s);
            charged[u][b] = landing_s + charge_s;
        }
        out[u].push(SortieSlot {
            takeoff_s,
            landing_s,
            takeoff_pad,
            landing_pad,
            battery: battery.map(|b| b as u32),
            wait_s: takeoff_s - ready_s,
            lost: false,
        });
        ready[u] = Some(landing_s + demand.turnaround_s);
    }
    Schedule { uavs: out }
}

/// The schedule of a plan's sorties (their flight times in `metrics`)
/// over `prepared`'s bases and fleet, `fixed` and `not_before_s` as in
/// [`Demand`].
pub fn for_plan(prepared: &Prepared, metrics: &FleetMetrics, fixed: &[Vec<SortieSlot>], not_before_s: f64) -> Schedule {
    let flights: Vec<Vec<f64>> =
        metrics.per_uav.iter().map(|u| u.sorties.iter().map(|s| s.flight_time_s).collect()).collect();
    let (base_of, pads) = bases_of(&prepared.bases, prepared.uavs.len());
    schedule(&Demand {
        flights: &flights,
        base_of: &base_of,
        pads: &pads,
        uavs: &prepared.uavs,
        turnaround_s: prepared.turnaround_s,
        fixed,
        not_before_s,
    })
}

/// Each of `uavs` UAVs' base (an index into `bases`), and each base's pads.
pub fn bases_of(bases: &[crate::base::Base], uavs: usize) -> (Vec<usize>, Vec<Option<Pads>>) {
    let mut base_of = vec![0; uavs];
    for (b, base) in bases.iter().enumerate() {
        for &u in &base.uavs {
            if let Some(slot) = base_of.get_mut(u) {
                *slot = b;
            }
        }
    }
    (base_of, bases.iter().map(|b| b.pads).collect())
}

/// Sets `metrics`' mission times from `schedule`: each UAV's is its last
/// landing (from the mission's start), the makespan the fleet's last, the
/// idle times and the fairness of mission times follow. Without pads,
/// batteries or a re-plan this changes nothing: the schedule flies the
/// sorties back to back.
pub fn apply(metrics: &mut FleetMetrics, schedule: &Schedule, turnaround_s: f64) {
    for (u, m) in metrics.per_uav.iter_mut().enumerate() {
        let end_s = schedule.end_s(u);
        // Back to back: flight times and turnarounds, summed as ever (the
        // schedule's own sum differs by rounding only).
        let back_to_back = m.flight_time_s + turnaround_s * m.sorties.len().saturating_sub(1) as f64;
        let scheduled = schedule.uavs.get(u).is_some_and(|s| !s.is_empty());
        m.mission_time_s = if scheduled && (end_s - back_to_back).abs() > 1e-6 { end_s } else { back_to_back };
    }
    let makespan_s = metrics.per_uav.iter().map(|u| u.mission_time_s).fold(0.0, f64::max);
    for u in &mut metrics.per_uav {
        u.idle_s = makespan_s - u.mission_time_s;
    }
    metrics.makespan_s = makespan_s;
    metrics.idle_s = metrics.per_uav.iter().map(|u| u.idle_s).sum();
    let times: Vec<f64> = metrics.per_uav.iter().map(|u| u.mission_time_s).collect();
    metrics.jain_mission_time = jain(&times);
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // the times here are whole seconds, exactly
mod tests {
    use super::*;

    fn uav(batteries: Option<crate::fleet::Batteries>) -> Uav {
        Uav {
            name: "u".into(),
            speed_mps: 10.0,
            hover_s: 0.0,
            climb_mps: 3.0,
            descent_mps: 1.5,
            wind: None,
            max_wind_mps: None,
            endurance_s: Some(300.0),
            usable_s: 240.0,
            batteries,
        }
    }

    fn run(flights: &[Vec<f64>], pads: Option<Pads>, fixed: &[Vec<SortieSlot>], not_before_s: f64) -> Schedule {
        let uavs = vec![uav(None); flights.len()];
        schedule(&Demand {
            flights,
            base_of: &vec![0; flights.len()],
            pads: &[pads],
            uavs: &uavs,
            turnaround_s: 60.0,
            fixed,
            not_before_s,
        })
    }

    #[test]
    fn one_pad_spaces_the_take_offs_and_keeps_the_landings_apart() {
        let s = run(&[vec![100.0], vec![100.0], vec![130.0]], Some(Pads { count: 1, interval_s: 30.0 }), &[], 0.0);
        let takeoffs: Vec<f64> = s.uavs.iter().map(|l| l[0].takeoff_s).collect();
        // UAV 1 at 30 s lands at 130 s, 30 s after UAV 0; UAV 2 (130 s in
        // the air) cannot leave at 60 s (it would land at 190 s, clear) —
        // it can: 60 s is free and so is 190 s.
        assert_eq!(takeoffs, vec![0.0, 30.0, 60.0]);
        assert_eq!(s.uavs[1][0].wait_s, 30.0);
        // Two pads: two at once.
        let s = run(&[vec![100.0], vec![100.0], vec![100.0]], Some(Pads { count: 2, interval_s: 30.0 }), &[], 0.0);
        let takeoffs: Vec<f64> = s.uavs.iter().map(|l| l[0].takeoff_s).collect();
        assert_eq!(takeoffs, vec![0.0, 0.0, 30.0]);
        assert_eq!((s.uavs[1][0].takeoff_pad, s.uavs[1][0].landing_pad), (Some(1), Some(1)));
    }

    #[test]
    fn a_take_off_waits_until_its_landing_finds_a_pad() {
        // UAV 0 lands at 100 s; UAV 1 (70 s flight) ready at 0 would land
        // at 70 s (free) and take off at 0 (taken): at 30 s it lands at
        // 100 s, on UAV 0's landing; the first clear take-off is 60 s.
        let s = run(&[vec![100.0], vec![70.0]], Some(Pads { count: 1, interval_s: 30.0 }), &[], 0.0);
        assert_eq!(s.uavs[1][0].takeoff_s, 60.0);
    }

    #[test]
    fn fixed_slots_stay_and_new_ones_wait_for_the_moment() {
        let fixed = vec![vec![SortieSlot {
            takeoff_s: 0.0,
            landing_s: 100.0,
            takeoff_pad: None,
            landing_pad: None,
            battery: None,
            wait_s: 0.0,
            lost: false,
        }]];
        let s = run(&[vec![100.0, 50.0]], None, &fixed, 500.0);
        assert_eq!(s.uavs[0][0], fixed[0][0]);
        assert_eq!(s.uavs[0][1].takeoff_s, 500.0);
        assert_eq!(s.uavs[0][1].wait_s, 0.0, "the moment is not a wait");
        let lost = vec![vec![SortieSlot { lost: true, ..fixed[0][0].clone() }]];
        let s = run(&[vec![100.0, 50.0]], None, &lost, 500.0);
        assert_eq!(s.uavs[0].len(), 1, "a lost UAV flies no more");
    }
}
