//! Sharing a re-plan's open cells: a sweep around each base, balanced on
//! the makespan from the moment.
//!
//! The open cells of a re-plan lie scattered (the parts of the field the
//! lost UAV and the sorties not begun would have flown), with the flown
//! cells between them; the UAVs left are free at different moments. Each
//! open cell goes to its nearest base with UAVs left; around each base
//! the cells are taken in the order of their direction from it (from the
//! widest empty direction on), and cut into one consecutive wedge a UAV,
//! each as large as the UAV can fly by a common finish: a UAV free later
//! takes less. A cell's cost for a UAV is its share of a sortie: the step
//! to it and its hover, and, with an endurance, its part of a sortie's way
//! out and back and of a turnaround. The wedges then get their tours and
//! sorties as any plan does.

use glam::DVec2;

use crate::assign::UavId;
use crate::assignment::{AssignStats, Assignment};
use crate::cells::CellId;
use crate::fleet::Uav;
use crate::scenario::Prepared;

/// The cost of cell `c` at `distance_m` from its base for `uav`, seconds.
fn cost(uav: &Uav, step_m: f64, distance_m: f64, turnaround_s: f64) -> f64 {
    let per_cell = uav.typical_s(step_m) + uav.hover_s;
    if !uav.limited() || per_cell <= 0.0 {
        return per_cell;
    }
    // Cells a sortie holds, and each one's share of the way out and back.
    let out_and_back = uav.typical_s(2.0 * distance_m);
    let holds = ((uav.usable_s - out_and_back) / per_cell).max(1.0);
    per_cell + (out_and_back + turnaround_s) / holds
}

/// The open cells of `sub` (its cells not closed: not a base's, not
/// flown) shared among its UAVs, UAV `i` free `ready[i]` seconds after the
/// moment. Each UAV's start is the cell of its wedge nearest to its base
/// (the lowest id on a tie); a UAV that takes no cell keeps its base.
pub fn sweep(sub: &Prepared, ready: &[f64]) -> Assignment {
    let grid = &sub.grid;
    let n = grid.len();
    let step = grid.spacing_m();
    let mut owner: Vec<Option<UavId>> = vec![None; n];
    let mut starts: Vec<CellId> = (0..sub.uavs.len()).map(|u| sub.depots.home(u)).collect();
    let bases: Vec<(DVec2, &[usize])> =
        sub.bases.iter().filter(|b| !b.uavs.is_empty()).map(|b| (b.point(), b.uavs.as_slice())).collect();
    let mut groups: Vec<Vec<(f64, f64, CellId)>> = vec![Vec::new(); bases.len()];
    for c in (0..n as CellId).filter(|&c| !sub.depots.occupies(c)) {
        let p = grid.point(c);
        let nearest = (0..bases.len()).min_by(|&a, &b| p.distance(bases[a].0).total_cmp(&p.distance(bases[b].0)));
        if let Some(b) = nearest {
            let v = p - bases[b].0;
            groups[b].push((v.y.atan2(v.x), v.length(), c));
        }
    }
    for ((_, uavs), cells) in bases.iter().zip(groups.iter_mut()) {
        if cells.is_empty() {
            continue;
        }
        cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        // Start after the widest empty direction, so that no wedge wraps
        // across it.
        let gap = |i: usize| {
            let next = cells[(i + 1) % cells.len()].0 + if i + 1 == cells.len() { std::f64::consts::TAU } else { 0.0 };
            next - cells[i].0
        };
        let widest = (0..cells.len()).max_by(|&a, &b| gap(a).total_cmp(&gap(b)).then(b.cmp(&a))).unwrap_or(0);
        let len = cells.len();
        cells.rotate_left((widest + 1) % len);
        share(sub, uavs, cells, ready, step, &mut owner, &mut starts);
    }
    Assignment { depots: sub.depots.clone(), starts, owner, stats: AssignStats::default(), tours_hint: None }
}

/// Cuts `cells` (in sweep order) into one wedge each for `uavs`, sized
/// for a common finish.
fn share(
    sub: &Prepared,
    uavs: &[usize],
    cells: &[(f64, f64, CellId)],
    ready: &[f64],
    step: f64,
    owner: &mut [Option<UavId>],
    starts: &mut [CellId],
) {
    let t = sub.turnaround_s;
    let free = |u: usize| ready.get(u).copied().unwrap_or(0.0);
    // Whether wedges cut in order, each UAV's as long as it can fly by
    // `finish`, take every cell.
    let takes_all = |finish: f64| -> bool {
        let mut next = 0;
        for &u in uavs {
            let budget = (finish - free(u)).max(0.0);
            let mut spent = 0.0;
            while let Some(&(_, distance, _)) = cells.get(next) {
                let c = cost(&sub.uavs[u], step, distance, t);
                if spent + c > budget {
                    break;
                }
                spent += c;
                next += 1;
            }
        }
        next >= cells.len()
    };
    // The least common finish at which they do, by bisection.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while !takes_all(hi) && hi < 1e12 {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = f64::midpoint(lo, hi);
        if takes_all(mid) { hi = mid } else { lo = mid }
    }
    let mut next = 0;
    for (k, &u) in uavs.iter().enumerate() {
        let budget = (hi - free(u)).max(0.0);
        let mut spent = 0.0;
        let first = next;
        while let Some(&(_, distance, c)) = cells.get(next) {
            let more = cost(&sub.uavs[u], step, distance, t);
            if spent + more > budget && k + 1 < uavs.len() {
                break;
            }
            spent += more;
            owner[c as usize] = Some(u as UavId);
            next += 1;
        }
        if let Some(&(_, _, c)) = cells[first..next].iter().min_by(|a, b| a.1.total_cmp(&b.1).then(a.2.cmp(&b.2))) {
            starts[u] = c;
        }
    }
}
