//! The balanced assigner: regions balanced on *mission time* (min-max),
//! beyond the paper.
//!
//! A uniform fleet without endurance balances tour *length* (its mission
//! times are the lengths over one speed plus the same hover time a cell;
//! balancing lengths keeps the plans of the releases before fleets). Any
//! other fleet balances mission time, estimated from the tour as its flight
//! time `F = length / speed + hover × cells` (the UAV's own speed and hover
//! time) plus, for a UAV with an endurance, `(s − 1) · c` for the sorties
//! its tour needs, counted fractionally: `s = max(1, F / C)`, where a
//! sortie holds `C` seconds of flight and one more sortie costs `c` (its
//! return to its base and the turnaround), both measured from the optimal
//! split of its tour ([`crate::sortie`]) whenever the tour is optimised
//! (`C` is the usable endurance while the tour fits one sortie). The
//! estimate is exact at a measured tour with several sorties, and charges
//! every cell its share of the returns and swaps; a whole-sortie step
//! would leave single-cell moves stuck in front of it.
//!
//! 1. **Seed**: cluster formation (connected, balanced on cell counts);
//!    balancing mission times, with turns by what the cells cost each UAV
//!    (its lattice step and hover time, and for a UAV with an endurance a
//!    share of the returns to its base, see `seed_cost`). Cells a UAV cannot reach within its
//!    endurance then go to one that can ([`crate::sortie::reassign_unreachable`]),
//!    and no move below ever gives a cell to a UAV that cannot reach it.
//! 2. **Tours**: each region's tour by nearest neighbour, 2-opt and Or-opt.
//! 3. **Balance**: the UAV with the longest mission gives one boundary cell
//!    to a neighbouring UAV when that makes the longer of the two missions
//!    shorter than the longest was. Lengths are estimated incrementally: the giver
//!    saves `d(p,c) + d(c,n) − d(p,n)` around the cell, the taker pays the
//!    cheapest insertion next to one of its tour points adjacent to the cell.
//!    The giver's region must stay connected (a local test on the six
//!    neighbours, a search only when that is not conclusive).
//! 4. **Polish**: when the longest tour cannot shrink, one sweep lets each
//!    UAV give its best boundary cell to a neighbour if that shortens the sum
//!    of their tours without making either longer than the longest
//!    (balancing mission times: than the longer of the two).
//! 5. The changed tours are optimised again and the next pass begins; the
//!    passes end when one changes nothing (or after a bounded number of
//!    passes and moves). Above [`FOCUSED_FROM_CELLS`] cells a changed tour
//!    is searched from the cells around its changes only, without a sweep
//!    proving it a local optimum (it was one before a few cells moved; the
//!    plan's tours are optimised in full at the end), and up to
//!    `MAX_FOCUSED_PASSES` passes are made instead of `MAX_PASSES`:
//!    at 1,000,000 cells a pass then costs a tenth of a full one, and the
//!    longest tour and the total both end shorter.
//! 6. **Routes** (fleets without an endurance, up to
//!    [`ROUTES_UP_TO_CELLS`] cells): the vehicle-routing search of
//!    [`super::routes`] over all tours at once: ruin and recreate on the
//!    longest mission, then on the total under that longest mission, then
//!    local search across tours. Regions may stop being contiguous there: a
//!    tour reaches through a neighbour's region where that makes the plan
//!    shorter.
//!
//! A UAV's start cell is never moved: it stays with its UAV.
//!
//! In a polygon area every length is a flown length: legs that would cross
//! a no-fly zone go around it ([`Grid::distance_m`]), in the tours and in
//! the transfer costs alike. **Pieces that adjacency does not connect** (a
//! zone across the field, islands) come from the seed, cluster formation,
//! which shares them out once its clusters cannot grow (see
//! [`super::cluster`]); a transfer still needs a neighbouring taker, so a
//! piece changes hands only along the borders inside it, and the giver's
//! region is only kept connected where it was connected.
//!
//! Every choice is deterministic (ties: lowest cell, then lowest UAV). The
//! final tours go to the tour planner as starting orders, so the plan's
//! tours are never longer than the ones balanced here.

use std::sync::Arc;

use super::cluster::ClusterFormation;
use super::routes::RouteSearch;
use super::{Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::fleet::Uav;
use crate::grid::{CellId, Grid, LatticePos};
use crate::sortie;
use crate::step::{Meter, Progress, STEP_WORK, Sliced, Step, StepMachine, UNITS_QUERY};
use crate::tour::{Tour, TourOptions, TourPlanner};

/// Lengths within this many metres count as equal.
const EPS_M: f64 = 1e-6;
/// Times within this many seconds count as equal.
const EPS_S: f64 = 1e-7;
/// How many lattice steps around a cell the local connectivity test looks
/// (a farther reconnection needs a flood of the region).
const NEARBY: i32 = 4;
/// The cells within [`NEARBY`] steps fit in this many slots (doubled columns).
const NEARBY_SLOTS: usize = ((2 * NEARBY + 1) * (4 * NEARBY + 1)) as usize;

/// Tour re-optimisation passes at most.
const MAX_PASSES: usize = 5;
/// Passes at most where they are focused ([`FOCUSED_FROM_CELLS`]).
const MAX_FOCUSED_PASSES: usize = 8;

enum Phase {
    Seed(Box<ClusterFormation>),
    /// Handing cells out of their owner's reach over (fleets with an endurance).
    Reach(Sliced),
    /// Optimising tours (all of them the first time, then the changed ones).
    Optimise(Box<Optimising>),
    /// Counting each cell's neighbours of other UAVs, listing boundaries,
    /// then checking each region's connectivity (the flood of the region
    /// being checked, when it has begun).
    Boundary(Sliced, Option<Flood>),
    /// Moves that shrink the longest mission (the search for the next
    /// one, when it has begun).
    Balance(Option<Box<Search>>),
    /// The polish sweep: the next UAV to give, whether one moved, the
    /// longest mission when the sweep began, and the search of the UAV's
    /// best move, when it has begun.
    Polish {
        next: usize,
        moved: bool,
        longest: f64,
        search: Option<Box<Search>>,
    },
    /// The route search over all tours at once ([`super::routes`]).
    Routes(Box<RouteSearch>),
    Done,
}

/// What comes after an optimisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Then {
    /// The boundaries, then the balance (after the first one).
    Boundary,
    /// The next pass.
    Balance,
    /// The end of the run.
    Finish,
}

/// Tours being optimised, a slice at a time: the UAVs' cells are listed,
/// their tours planned, then measured one UAV after the other.
struct Optimising {
    all: bool,
    then: Then,
    /// The UAVs whose tours are optimised.
    uavs: Vec<usize>,
    listing: Option<super::Listing>,
    planner: Option<TourPlanner>,
    /// The optimised tours, measured from the back (one UAV at a time).
    optimised: Vec<Tour>,
    /// The UAV whose optimised tour is being measured (its length and
    /// positions over steps, then its packing).
    measuring: Option<usize>,
}

/// Which cluster formation seeds a balanced run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Seed {
    /// The paper's turns: balanced on cell counts.
    ByCount,
    /// Turns by what the cells cost each UAV (`seed_cost`).
    ByCost,
}

/// Most cells for which the balanced method ends with the route search
/// ([`super::routes`]; fleets without an endurance).
pub const ROUTES_UP_TO_CELLS: usize = 20_000;

/// Above this many cells the tours re-optimised between balancing passes
/// are searched around their changes only ([`TourPlanner::focused`]).
pub const FOCUSED_FROM_CELLS: usize = 20_000;

/// Most cells for which a balanced run of mission times tries both seeds.
pub const BOTH_SEEDS_UP_TO_CELLS: usize = 20_000;

/// The balanced method for a fleet: balancing mission times on at most
/// [`BOTH_SEEDS_UP_TO_CELLS`] cells, it balances from both seeds (cell
/// counts, then costs) and keeps the smaller measured makespan (ties: the
/// first); otherwise one run from the costs seed (or, balancing lengths,
/// from the paper's).
pub struct BalancedFleet {
    runs: Vec<Balanced>,
    done: Vec<(f64, Assignment)>,
    /// Work of the runs that are over.
    work_done: u64,
}

impl BalancedFleet {
    /// Prepares the run(s) for `uavs` (one per start cell).
    pub fn new(grid: &Arc<Grid>, depots: &Depots, starts: &[CellId], uavs: &[Uav], turnaround_s: f64) -> BalancedFleet {
        let both = !Balanced::balances_lengths(uavs) && grid.len() <= BOTH_SEEDS_UP_TO_CELLS;
        let seeds: &[Seed] = if both { &[Seed::ByCount, Seed::ByCost] } else { &[Seed::ByCost] };
        let runs = seeds
            .iter()
            .rev()
            .map(|&seed| Balanced::with_seed(Arc::clone(grid), depots, starts, uavs.to_vec(), turnaround_s, seed))
            .collect();
        BalancedFleet { runs, done: Vec::new(), work_done: 0 }
    }

    /// Whether the runs end with the route search (the default; off, the
    /// plans of the releases before it).
    #[must_use]
    pub fn with_routes(mut self, routes: bool) -> BalancedFleet {
        self.runs.iter_mut().for_each(|run| run.routes = routes);
        self
    }
}

impl StepMachine for BalancedFleet {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if let Some(run) = self.runs.last_mut() {
            let step = run.step();
            if run.is_finished() || matches!(step, Step::Done(_)) {
                let makespan = run.measured_makespan();
                self.work_done += run.work();
                self.done.push((makespan, run.take_assignment()));
                if let Some(run) = self.runs.pop() {
                    crate::step::retire(run);
                }
                if self.runs.is_empty() {
                    // Over: the result is handed over by `take_assignment`.
                    return Step::Running(Progress { done: 1, total: 1 });
                }
            }
            if let Some(run) = self.runs.last() {
                // The runs one after the other, on one scale.
                let p = run.progress();
                let (k, n) = (self.done.len(), self.done.len() + self.runs.len());
                return Step::Running(Progress { done: k * p.total + p.done, total: n * p.total });
            }
        }
        self.finished()
    }

    fn work(&self) -> u64 {
        self.runs.iter().map(StepMachine::work).sum::<u64>() + self.work_done
    }

    /// Runs to the end, optimising tours on every core natively (the same
    /// assignment as stepping).
    fn run_to_end(&mut self) -> Assignment {
        self.runs.iter_mut().for_each(|run| run.parallel = true);
        loop {
            let step = self.step();
            if self.is_finished() {
                return self.take_assignment();
            }
            if let Step::Done(a) = step {
                return a;
            }
        }
    }
}

impl BalancedFleet {
    /// The result once every run is over.
    fn finished(&self) -> Step<Assignment> {
        match self.best() {
            Some(k) => Step::Done(self.done[k].1.clone()),
            None => Step::Done(Assignment::empty()),
        }
    }

    /// Which finished run's result is the plan's: the smallest makespan;
    /// ties: the first run.
    fn best(&self) -> Option<usize> {
        self.done.iter().enumerate().min_by(|a, b| a.1.0.total_cmp(&b.1.0).then(a.0.cmp(&b.0))).map(|(k, _)| k)
    }
}

impl Assigner for BalancedFleet {
    fn assignment(&self) -> &Assignment {
        match (self.runs.last(), self.done.last()) {
            (Some(run), _) => run.assignment(),
            (None, Some((_, a))) => a,
            (None, None) => unreachable_assignment(),
        }
    }

    fn is_finished(&self) -> bool {
        self.runs.is_empty()
    }

    fn take_assignment(&mut self) -> Assignment {
        let Some(k) = self.best() else { return Assignment::empty() };
        let best = self.done.swap_remove(k).1;
        crate::step::retire(std::mem::take(&mut self.done));
        best
    }
}

/// An empty assignment (a fleet run always has a run or a result; this is
/// only there so that `assignment` never panics).
fn unreachable_assignment() -> &'static Assignment {
    static EMPTY: std::sync::OnceLock<Assignment> = std::sync::OnceLock::new();
    EMPTY.get_or_init(Assignment::empty)
}

/// What a cell costs each UAV in the seed's turns: the lattice step and the
/// hover, plus its share of a sortie's return to its base and battery swap,
/// `(2r / speed + turnaround) / K`, where `r` is the cell's distance from
/// the UAV's base and `K` the most cells a sortie reaching that far could hold (at
/// most the lattice's and the hover's limit: an estimate, not a bound).
fn seed_cost(grid: &Arc<Grid>, depots: &Depots, uavs: &[Uav], turnaround_s: f64) -> super::cluster::CellCost {
    let grid = Arc::clone(grid);
    let uavs = uavs.to_vec();
    let homes: Vec<_> = (0..uavs.len()).map(|u| grid.point(depots.home(u))).collect();
    let d = grid.spacing_m();
    Box::new(move |uav, cell| {
        let u = &uavs[uav];
        let step = u.typical_s(d) + u.hover_s;
        if !u.limited() {
            return step;
        }
        let r = grid.point(cell).distance(homes[uav]);
        let by_hover =
            if u.hover_s > 0.0 { ((u.usable_s - u.typical_s(2.0 * r)) / u.hover_s).floor() } else { f64::INFINITY };
        let by_legs = ((u.usable_s - u.typical_s(d)) / step).floor();
        let per_sortie = by_hover.min(by_legs).max(1.0);
        step + (u.typical_s(2.0 * r) + turnaround_s) / per_sortie
    })
}

/// How a UAV's flight time packs into sorties: the flight time a sortie
/// holds on average, and what one more sortie costs.
#[derive(Debug, Clone, Copy)]
struct Packing {
    capacity_s: f64,
    extra_sortie_s: f64,
}

impl Packing {
    /// One sortie, whatever the flight time.
    const UNLIMITED: Packing = Packing { capacity_s: f64::INFINITY, extra_sortie_s: 0.0 };
}

/// A move of one cell from one UAV to a neighbouring one.
#[derive(Debug, Clone, Copy)]
struct Transfer {
    cell: CellId,
    from: UavId,
    to: UavId,
    /// Insert after this position of the taker's tour.
    after: usize,
}

/// A flood fill of one UAV's region that goes on over steps: the cells
/// still to expand and how many it reached (marked with `stamp`).
#[derive(Debug)]
struct Flood {
    stamp: u32,
    stack: Vec<CellId>,
    found: usize,
}

/// Whether a connected region stays connected without one of its cells,
/// found over steps: one search from each of the cell's neighbours in the
/// region at once, a cell at a time in turn. Searches that meet join; the
/// region stays connected when they all have joined, and falls apart when
/// a group of them runs out of cells first (so the work is about six
/// times the smaller side, not the whole region).
#[derive(Debug)]
struct RingFlood {
    stamp: u32,
    /// Per search: the cells still to expand.
    stacks: Vec<Vec<CellId>>,
    /// Per search: the search it joined (union-find over the searches).
    parent: Vec<usize>,
    /// Groups of searches not joined yet.
    groups: usize,
    /// The search to expand next.
    next: usize,
}

impl RingFlood {
    fn find(&self, mut k: usize) -> usize {
        while self.parent[k] != k {
            k = self.parent[k];
        }
        k
    }

    /// Whether no search of `k`'s group has cells left to expand.
    fn closed(&self, k: usize) -> bool {
        let group = self.find(k);
        (0..self.stacks.len()).all(|j| self.find(j) != group || self.stacks[j].is_empty())
    }
}

/// Where a transfer search stands after a slice.
enum Searched {
    /// Candidates are left.
    Going,
    /// Every candidate was looked at: the best transfer (none if no move helps).
    Over(Option<Transfer>),
}

/// Which moves a transfer search counts.
#[derive(Debug, Clone, Copy)]
enum Goal {
    /// The longer of the two missions after the move is shorter than the
    /// giver's was.
    Shrink,
    /// The polish rule (see [`Balanced::polish_accepts`]), for a sweep that
    /// began when the longest mission was `longest`.
    Polish { longest: f64 },
}

/// What a transfer still has to bring up to date, a slice at a time: for
/// the giver then the taker, its tour's length (summed leg by leg, as
/// [`crate::tour::tour_length_m`] does), then its cells' tour positions; then, when the
/// taker's region was in pieces, whether the cell joined them.
#[derive(Debug, Clone, Copy)]
struct Settle {
    uavs: [usize; 2],
    /// 0, 1: the giver's length, positions; 2, 3: the taker's.
    part: usize,
    next: usize,
    total: f64,
    check_connected: bool,
}

/// Work units of one candidate of a transfer search (see [`Balanced::search_slice`]).
const CANDIDATE_UNITS: u64 = 8 * UNITS_QUERY;

/// Legs or positions a settle slice handles between two looks at the meter.
const SETTLE_PER_CHECK: usize = 2048;

/// The search for the best transfer of a boundary cell of one UAV, a
/// candidate at a time (it goes on over steps; nothing else changes the
/// regions meanwhile).
#[derive(Debug)]
struct Search {
    from: UavId,
    goal: Goal,
    /// The giver's mission time before the move.
    from_old: f64,
    /// The giver's boundary cells' tour positions, in tour order (as a scan
    /// of the whole tour would meet them), and the next one to look at.
    candidates: Vec<usize>,
    next: usize,
    best: Option<(f64, Transfer)>,
    /// A candidate whose look waits for a flood of the giver's region
    /// without its cell (over steps), and that flood.
    flooding: Option<usize>,
    flood: Option<RingFlood>,
}

/// A candidate's look stopped: it needs to know whether the giver's region
/// stays connected without the cell, which takes a flood of the region.
struct NeedsFlood;

/// The balanced assigner's step machine.
pub struct Balanced {
    grid: Arc<Grid>,
    phase: Phase,
    assignment: Assignment,
    tours: Vec<Tour>,
    lengths: Vec<f64>,
    /// Position of each cell in its owner's tour.
    position: Vec<u32>,
    /// Whether each cell is a UAV's start cell (never moved: it stays with its UAV).
    is_start: Vec<bool>,
    /// UAVs whose tours changed since they were last optimised.
    dirty: Vec<bool>,
    /// Per UAV: the cells around which its tour changed since it was last
    /// optimised (a cell that came, its tour neighbours; those of one that left).
    changed: Vec<Vec<CellId>>,
    /// Per cell: how many of its neighbours another UAV owns.
    others: Vec<u8>,
    /// Per UAV: whether its region is connected (pieces of a polygon area may not be).
    connected: Vec<bool>,
    /// Visited marks of the connectivity search: the current stamp, and
    /// each cell's last stamp.
    marks: std::cell::RefCell<(u32, Vec<u32>)>,
    /// Per cell marked by a [`RingFlood`]: the search that reached it.
    labels: std::cell::RefCell<Vec<u8>>,
    /// Per UAV: its cells that border another UAV's (the only ones a transfer moves).
    boundary: Vec<std::collections::HashSet<CellId>>,
    /// A transfer's bookkeeping still under way (over several steps).
    settle: Option<Settle>,
    moves: usize,
    max_moves: usize,
    passes: usize,
    uavs: Vec<Uav>,
    turnaround_s: f64,
    /// Per UAV: how its flight time packs into sorties, as last measured.
    packing: Vec<Packing>,
    /// Per UAV: its mission time (optimally split sorties), as last measured.
    missions: Vec<f64>,
    /// Per UAV in a wind: seconds per metre of its tour, as last measured
    /// (its flight time in the wind less its hovers, over its length).
    rates: Vec<std::cell::Cell<f64>>,
    /// Balancing mission times: the assignment and tours of the smallest
    /// measured makespan so far (the moves work on estimates, so a pass can
    /// make the real makespan worse).
    best: Option<(f64, Vec<Option<UavId>>, Vec<Tour>)>,
    /// The makespan of the kept assignment, once finished.
    best_makespan: f64,
    /// Balance tour lengths (a uniform fleet without endurance), not times.
    by_length: bool,
    /// Costs within this much count as equal (metres or seconds).
    eps: f64,
    meter: Meter,
    /// Work done inside searches that only read the state (added to the meter after them).
    searched: std::cell::Cell<u64>,
    /// Optimise tours on every core at once (running to the end natively).
    parallel: bool,
    /// End with the route search where it applies.
    routes: bool,
}

impl Balanced {
    /// Prepares a run for a uniform fleet without endurance (10 m/s, 5 s
    /// hover); `starts` holds one distinct start cell per UAV, none of them a base's cell.
    pub fn new(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> Balanced {
        let mission = crate::mission::Mission::default();
        let uavs = crate::fleet::Fleet::default().resolve(starts.len(), &mission).unwrap_or_default();
        Balanced::for_fleet(grid, depots, starts, uavs, 0.0)
    }

    /// Prepares a run for `uavs` (one per start cell), with `turnaround_s`
    /// between two sorties.
    pub fn for_fleet(
        grid: Arc<Grid>,
        depots: &Depots,
        starts: &[CellId],
        uavs: Vec<Uav>,
        turnaround_s: f64,
    ) -> Balanced {
        Balanced::with_seed(grid, depots, starts, uavs, turnaround_s, Seed::ByCost)
    }

    /// `uavs`, or the default uniform fleet when they are not one per start cell.
    fn one_per_start(uavs: Vec<Uav>, starts: usize) -> Vec<Uav> {
        if uavs.len() == starts {
            return uavs;
        }
        let mission = crate::mission::Mission::default();
        crate::fleet::Fleet::default().resolve(starts, &mission).unwrap_or_default()
    }

    /// Whether `uavs` balance tour lengths (a uniform fleet without endurance).
    fn balances_lengths(uavs: &[Uav]) -> bool {
        uavs.windows(2).all(|w| (w[0].speed_mps, w[0].hover_s) == (w[1].speed_mps, w[1].hover_s))
            && uavs.iter().all(|u| !u.limited() && u.wind.is_none())
    }

    /// Like [`Balanced::for_fleet`], from the given seed (balancing lengths
    /// always seeds by cell counts).
    fn with_seed(
        grid: Arc<Grid>,
        depots: &Depots,
        starts: &[CellId],
        uavs: Vec<Uav>,
        turnaround_s: f64,
        seed: Seed,
    ) -> Balanced {
        let uavs = Balanced::one_per_start(uavs, starts.len());
        let by_length = Balanced::balances_lengths(&uavs);
        let seed = if by_length || uavs.len() != starts.len() || seed == Seed::ByCount {
            ClusterFormation::new(Arc::clone(&grid), depots, starts)
        } else {
            ClusterFormation::by_cost(Arc::clone(&grid), depots, starts, seed_cost(&grid, depots, &uavs, turnaround_s))
        };
        let seed = seed.rescuing_starved();
        let assignment = Assignment::with_starts(grid.len(), depots, starts);
        let n = grid.len();
        let mut is_start = vec![false; n];
        for &s in starts {
            is_start[s as usize] = true;
        }
        Balanced {
            is_start,
            phase: Phase::Seed(Box::new(seed)),
            assignment,
            tours: Vec::new(),
            lengths: Vec::new(),
            position: vec![0; n],
            dirty: vec![false; starts.len()],
            changed: vec![Vec::new(); starts.len()],
            others: Vec::new(),
            marks: std::cell::RefCell::new((0, Vec::new())),
            labels: std::cell::RefCell::new(Vec::new()),
            connected: Vec::new(),
            settle: None,
            boundary: Vec::new(),
            moves: 0,
            max_moves: 4 * n + 100,
            passes: 0,
            packing: vec![Packing::UNLIMITED; uavs.len()],
            missions: vec![0.0; uavs.len()],
            rates: uavs.iter().map(|u| std::cell::Cell::new(u.typical_s_per_m())).collect(),
            best: None,
            best_makespan: f64::INFINITY,
            by_length,
            eps: if by_length { EPS_M } else { EPS_S },
            meter: Meter::default(),
            searched: std::cell::Cell::new(0),
            parallel: false,
            routes: true,
            uavs,
            turnaround_s,
            grid,
        }
    }

    /// The depot of UAV `uav`.
    fn home(&self, uav: usize) -> CellId {
        self.assignment.depots.home(uav)
    }

    fn dist(&self, a: CellId, b: CellId) -> f64 {
        self.grid.distance_m(a, b)
    }

    /// Starts optimising the tours of every dirty UAV (all of them the first time).
    fn optimise(&mut self, all: bool, then: Then) -> Phase {
        let wanted: Vec<bool> = (0..self.assignment.uavs()).map(|u| all || self.dirty[u]).collect();
        let uavs = (0..wanted.len()).filter(|&u| wanted[u]).collect();
        if all {
            self.tours = vec![Vec::new(); wanted.len()];
            self.lengths = vec![0.0; wanted.len()];
        }
        let listing = Some(super::Listing::new(self.grid.len(), wanted));
        Phase::Optimise(Box::new(Optimising {
            all,
            then,
            uavs,
            listing,
            planner: None,
            optimised: Vec::new(),
            measuring: None,
        }))
    }

    /// Works on an optimisation until the budget is spent (natively, with
    /// `parallel`, the tours at once on every core); returns whether it is over.
    fn optimise_slice(&mut self, job: &mut Optimising, parallel: bool) -> bool {
        if let Some(listing) = &mut job.listing {
            if !listing.advance(&self.assignment.owner, &mut self.meter) {
                return false;
            }
            let Some(listing) = job.listing.take() else { return false };
            let mut lists = listing.into_lists();
            let chosen: Vec<Vec<CellId>> = job.uavs.iter().map(|&u| std::mem::take(&mut lists[u])).collect();
            // The tours to improve start the planner's (moved, not copied:
            // each comes back optimised before anything reads it again).
            let initial = job
                .uavs
                .iter()
                .map(|&u| if job.all { None } else { self.tours.get_mut(u).map(std::mem::take) })
                .collect();
            let options = TourOptions { or_opt: true, kicks: false };
            let homes = job.uavs.iter().map(|&u| self.home(u)).collect();
            let stretches = job.uavs.iter().map(|&u| self.uavs[u].stretch()).collect();
            let mut planner =
                TourPlanner::with_options(Arc::clone(&self.grid), homes, chosen, options, initial).in_wind(stretches);
            // Between passes on a large area, each changed tour is searched
            // around its changes only: it was a local optimum before a few
            // cells moved (the plan's tours are optimised in full at the end).
            let changed = std::mem::take(&mut self.changed);
            if job.then == Then::Balance && self.grid.len() > FOCUSED_FROM_CELLS {
                planner = planner.focused(job.uavs.iter().map(|&u| changed.get(u).cloned()).collect());
            }
            self.changed = vec![Vec::new(); self.assignment.uavs()];
            job.planner = Some(planner);
            return false;
        }
        if let Some(planner) = &mut job.planner {
            let before = planner.work();
            let finished = if parallel {
                Some(planner.finish())
            } else {
                let step = planner.step();
                self.meter.add(planner.work() - before);
                match step {
                    Step::Done(tours) => Some(tours),
                    Step::Running(_) if planner.is_finished() => Some(planner.take_tours()),
                    Step::Running(_) => None,
                }
            };
            let Some(mut tours) = finished else { return false };
            tours.reverse();
            job.optimised = tours;
            job.planner = None;
            return false;
        }
        // Each tour's length and positions over steps (a settle of its UAV
        // alone), then its packing.
        if let Some(u) = job.measuring.take() {
            (self.packing[u], self.missions[u]) = self.measure_packing(u, &self.tours[u], self.lengths[u]);
        }
        while let Some(tour) = job.optimised.pop() {
            let u = job.uavs[job.uavs.len() - job.optimised.len() - 1];
            self.tours[u] = tour;
            self.dirty[u] = false;
            self.settle = Some(Settle { uavs: [u, u], part: 2, next: 0, total: 0.0, check_connected: false });
            if !self.settle_slice() {
                job.measuring = Some(u);
                return false;
            }
            (self.packing[u], self.missions[u]) = self.measure_packing(u, &self.tours[u], self.lengths[u]);
            if self.meter.spent() && !job.optimised.is_empty() {
                return false;
            }
        }
        if !self.by_length {
            let makespan = self.missions.iter().copied().fold(0.0, f64::max);
            if self.best.as_ref().is_none_or(|(b, _, _)| makespan < b - EPS_S) {
                self.best = Some((makespan, self.assignment.owner.clone(), self.tours.clone()));
            }
        }
        true
    }

    /// How `uav`'s flight time packs into sorties when it flies `tour` (of
    /// flown length `length`) in optimally split sorties, and its mission time.
    fn measure_packing(&self, uav: usize, tour: &[CellId], length: f64) -> (Packing, f64) {
        let u = &self.uavs[uav];
        let flight = self.flight_s(uav, tour, length);
        if !u.limited() || tour.len() <= 1 {
            return (Packing::UNLIMITED, flight);
        }
        let Ok(sorties) = sortie::split(&self.grid, self.home(uav), &tour[1..], u, self.turnaround_s) else {
            return (Packing::UNLIMITED, flight);
        };
        let mission = sortie::mission_time_s(&self.grid, &sorties, u, self.turnaround_s);
        let count = sorties.len().max(1) as f64;
        let extra_sortie = if count > 1.0 {
            (mission - flight) / (count - 1.0)
        } else {
            // No return measured yet: a turnaround and a flight out and back
            // to the tour's mean distance from its base.
            let home = self.home(uav);
            let mean = tour[1..].iter().map(|&c| self.dist(home, c)).sum::<f64>() / (tour.len() - 1) as f64;
            self.turnaround_s + self.per_m_s(uav, 2.0 * mean)
        };
        // One sortie holds up to the usable endurance; several hold what they hold on average.
        let capacity = if count > 1.0 { (flight / count).min(u.usable_s) } else { u.usable_s };
        (Packing { capacity_s: capacity, extra_sortie_s: extra_sortie.max(0.0) }, mission)
    }

    /// The flight time of `uav`'s closed `tour` of flown length `length`:
    /// in a wind, every leg at its ground speed (and the tour's seconds per
    /// metre kept for the estimates).
    fn flight_s(&self, uav: usize, tour: &[CellId], length: f64) -> f64 {
        let u = &self.uavs[uav];
        if u.wind.is_none() {
            return u.flight_time_s(length, tour.len().saturating_sub(1));
        }
        let flight = u.sortie_time_s(&self.grid, tour, length);
        if length > 0.0 {
            let hovers: f64 = tour[1..].iter().map(|&c| u.hover_at_s(self.grid.own_hover_s(c))).sum();
            self.rates[uav].set((flight - hovers) / length);
        }
        flight
    }

    /// Seconds `uav` takes for `metres` of tour: at its speed in calm air,
    /// at its tour's measured rate in a wind.
    fn per_m_s(&self, uav: usize, metres: f64) -> f64 {
        let u = &self.uavs[uav];
        match u.wind {
            None => metres / u.speed_mps,
            Some(_) => metres * self.rates[uav].get(),
        }
    }

    /// Estimated mission time of `uav` with a tour of `length` over `cells` cells.
    fn time(&self, uav: usize, length: f64, cells: usize) -> f64 {
        if self.by_length {
            return length;
        }
        let flight = match self.uavs[uav].wind {
            None => self.uavs[uav].flight_time_s(length, cells),
            Some(_) => self.per_m_s(uav, length) + self.uavs[uav].hover_s * cells as f64,
        };
        let p = &self.packing[uav];
        if !p.capacity_s.is_finite() {
            return flight;
        }
        let sorties = (flight / p.capacity_s).max(1.0);
        flight + (sorties - 1.0) * p.extra_sortie_s
    }

    /// Estimated mission time of `uav` now.
    fn time_now(&self, uav: usize) -> f64 {
        self.time(uav, self.lengths[uav], self.tours[uav].len().saturating_sub(1))
    }

    fn longest(&self) -> f64 {
        (0..self.lengths.len()).map(|u| self.time_now(u)).fold(0.0, f64::max)
    }

    /// Whether removing `cell` keeps `uav`'s region connected, where that
    /// shows near the cell; `None` where only a flood of the region without
    /// the cell tells ([`Balanced::flood_slice`]).
    fn stays_connected_nearby(&self, cell: CellId, uav: UavId) -> Option<bool> {
        let pos = self.grid.lattice_pos(cell);
        let ring: Vec<bool> = LatticePos::NEIGHBOUR_OFFSETS
            .iter()
            .map(|&(dx, dy)| {
                self.grid
                    .cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy })
                    .is_some_and(|nb| self.assignment.owner[nb as usize] == Some(uav))
            })
            .collect();
        let members = ring.iter().filter(|&&m| m).count();
        if members == 0 {
            return Some(false); // an isolated cell: nothing would be left to connect
        }
        let runs = (0..6).filter(|&k| ring[k] && !ring[(k + 5) % 6]).count();
        if runs <= 1 {
            return Some(true); // the neighbours form one arc: removal is local
        }
        // A region in pieces (a polygon area's) stays in pieces: the search
        // below would find it disconnected whatever the cell.
        if !self.connected[uav as usize] {
            return Some(false);
        }
        // A connected region stays connected iff the cell's neighbours in it
        // still reach each other: first look for that near the cell.
        if self.ring_reconnects_nearby(cell, uav) {
            return Some(true);
        }
        // Otherwise a flood of the region without `cell` tells.
        None
    }

    /// Whether the neighbours of `cell` that `uav` owns reach each other
    /// through `uav`'s cells within [`NEARBY`] steps of `cell`, avoiding `cell`
    /// (when they do, the region stays connected without it; when they do
    /// not nearby, a flood of the region tells).
    fn ring_reconnects_nearby(&self, cell: CellId, uav: UavId) -> bool {
        let mine = |c: CellId| self.assignment.owner[c as usize] == Some(uav);
        let ring: Vec<CellId> = self.grid.neighbours(cell).filter(|&nb| mine(nb)).collect();
        let Some(&first) = ring.first() else { return false };
        let centre = self.grid.lattice_pos(cell);
        // The cells within `NEARBY` steps of `cell`, by their offset from it.
        let slot = |c: CellId| {
            let p = self.grid.lattice_pos(c);
            let (dx, dy) = (p.hx - centre.hx, p.row - centre.row);
            // Hexagonal distance in doubled-x coordinates.
            let steps = dy.abs() + ((dx.abs() - dy.abs()).max(0) / 2);
            (steps <= NEARBY).then(|| ((dy + NEARBY) * (4 * NEARBY + 1) + dx + 2 * NEARBY) as usize)
        };
        let mut seen = [false; NEARBY_SLOTS];
        let mark = |seen: &mut [bool; NEARBY_SLOTS], c: CellId| {
            slot(c).is_some_and(|k| !std::mem::replace(&mut seen[k], true))
        };
        mark(&mut seen, first);
        let mut stack = vec![first];
        while let Some(c) = stack.pop() {
            for nb in self.grid.neighbours(c) {
                if nb != cell && mine(nb) && mark(&mut seen, nb) {
                    stack.push(nb);
                }
            }
        }
        ring.iter().all(|&r| slot(r).is_some_and(|k| seen[k]))
    }

    /// Starts the search for the best transfer of a boundary cell of `from`.
    fn start_search(&self, from: UavId, goal: Goal) -> Search {
        let mut candidates: Vec<usize> =
            self.boundary[from as usize].iter().map(|&c| self.position[c as usize] as usize).collect();
        candidates.sort_unstable();
        if self.tours[from as usize].len() <= 2 {
            candidates.clear(); // keep at least one cell
        }
        self.searched.set(self.searched.get() + candidates.len() as u64);
        Search {
            from,
            goal,
            from_old: self.time_now(from as usize),
            candidates,
            next: 0,
            best: None,
            flooding: None,
            flood: None,
        }
    }

    /// Whether a move counts for `goal`, from the estimated mission times
    /// after and before it.
    fn accepts(&self, goal: Goal, from_t: f64, to_t: f64, from_old: f64, to_old: f64) -> bool {
        match goal {
            Goal::Shrink => from_t.max(to_t) < from_old - self.eps,
            Goal::Polish { longest } => self.polish_accepts(longest, from_t, to_t, from_old, to_old),
        }
    }

    /// Looks at candidates until the step's budget is spent. A candidate
    /// that needs its giver's region flooded waits for the flood (over
    /// steps), then is looked at again knowing the answer.
    fn search_slice(&mut self, search: &mut Search) -> Searched {
        loop {
            let known = if let Some(k) = search.flooding {
                let cell = self.tours[search.from as usize][k];
                let Some(connected) = self.ring_flood_slice(search.from, cell, &mut search.flood) else {
                    return Searched::Going;
                };
                search.flooding = None;
                Some(connected)
            } else {
                if search.next >= search.candidates.len() {
                    break;
                }
                if self.meter.spent() {
                    return Searched::Going;
                }
                None
            };
            let k = search.candidates[search.next];
            if self.consider(search, k, known).is_err() {
                search.flooding = Some(k);
                continue;
            }
            search.next += 1;
            // A candidate reads its neighbours, both tours around it and
            // the regions' marks, scattered over the area's arrays: several
            // queries' worth on a large area.
            self.meter.add(CANDIDATE_UNITS + self.searched.take());
        }
        Searched::Over(search.best.take().map(|(_, t)| t))
    }

    /// Weighs the moves of the giver's cell at tour position `k` to each
    /// neighbouring taker, keeping the best (ties: lowest cell, then taker).
    /// A move counts only if the giver's region stays connected: `known`
    /// when a flood told, else decided near the cell, or (before anything
    /// changed) [`NeedsFlood`].
    fn consider(&self, search: &mut Search, k: usize, known: Option<bool>) -> Result<(), NeedsFlood> {
        let from = search.from;
        let tour = &self.tours[from as usize];
        let m = tour.len();
        let cell = tour[k];
        if self.is_start[cell as usize] {
            return Ok(()); // a start cell stays with its UAV
        }
        // Only boundary cells move: look at the neighbours' owners first.
        let mut takers: Vec<UavId> = self
            .grid
            .neighbours(cell)
            .filter_map(|nb| self.assignment.owner[nb as usize])
            .filter(|&t| t != from)
            .collect();
        if takers.is_empty() {
            return Ok(());
        }
        takers.sort_unstable();
        takers.dedup();
        let (p, n) = (tour[k - 1], tour[(k + 1) % m]);
        let saving = self.dist(p, cell) + self.dist(cell, n) - self.dist(p, n);
        let from_time = self.time(from as usize, self.lengths[from as usize] - saving, m - 2);
        for &to in &takers {
            let home = self.home(to as usize);
            if !self.uavs[to as usize].reaches_from(&self.grid, (home, cell), self.dist(home, cell)) {
                continue;
            }
            let target = &self.tours[to as usize];
            let t = target.len();
            // Insertion next to the taker's points adjacent to the cell (and its base).
            let mut anchors: Vec<usize> = self
                .grid
                .neighbours(cell)
                .filter(|&nb| self.assignment.owner[nb as usize] == Some(to))
                .map(|nb| self.position[nb as usize] as usize)
                .collect();
            if self.grid.adjacent(cell, home) {
                anchors.push(0);
            }
            let mut cost = f64::INFINITY;
            let mut after = 0;
            for a in anchors {
                for e in [a, (a + t - 1) % t] {
                    let (u, v) = (target[e], target[(e + 1) % t]);
                    let c = self.dist(u, cell) + self.dist(cell, v) - self.dist(u, v);
                    if c < cost - EPS_M || (c <= cost + EPS_M && e < after) {
                        cost = c;
                        after = e;
                    }
                }
            }
            let to_time = self.time(to as usize, self.lengths[to as usize] + cost, t);
            if !self.accepts(search.goal, from_time, to_time, search.from_old, self.time_now(to as usize)) {
                continue;
            }
            let score = from_time.max(to_time);
            let candidate = Transfer { cell, from, to, after };
            let better = search
                .best
                .as_ref()
                .is_none_or(|(s, b)| score < s - self.eps || (score <= s + self.eps && (cell, to) < (b.cell, b.to)));
            if better {
                let connected = match known {
                    Some(connected) => connected,
                    None => self.stays_connected_nearby(cell, from).ok_or(NeedsFlood)?,
                };
                if connected {
                    search.best = Some((score, candidate));
                }
            }
        }
        Ok(())
    }

    /// Starts counting every cell's neighbours of other UAVs, listing each
    /// UAV's boundary and checking each region's connectivity.
    fn build_boundary(&mut self) -> Phase {
        let n = self.grid.len();
        self.others = vec![0; n];
        self.boundary = vec![std::collections::HashSet::new(); self.assignment.uavs()];
        self.connected = vec![true; self.assignment.uavs()];
        Phase::Boundary(Sliced::new(n + self.assignment.uavs()), None)
    }

    /// Works on the boundaries until the budget is spent; returns whether they are complete.
    fn boundary_slice(&mut self, slice: &mut Sliced, flood: &mut Option<Flood>) -> bool {
        let n = self.grid.len();
        while !slice.over() && !self.meter.spent() {
            let k = slice.next;
            if k >= n {
                let uav = (k - n) as UavId;
                if let Some(connected) = self.flood_slice(uav, None, flood) {
                    self.connected[uav as usize] = connected;
                    slice.next += 1;
                }
                continue;
            }
            slice.next += 1;
            self.meter.add(8);
            let cell = k as CellId;
            let Some(owner) = self.assignment.owner[k] else { continue };
            let count = self
                .grid
                .neighbours(cell)
                .filter(|&nb| self.assignment.owner[nb as usize].is_some_and(|o| o != owner))
                .count();
            self.others[k] = count as u8;
            if count > 0 {
                self.boundary[owner as usize].insert(cell);
            }
        }
        slice.over()
    }

    /// A fresh stamp for the visited marks of a search (the array is never cleared).
    fn fresh_marks(&self) -> std::cell::RefMut<'_, (u32, Vec<u32>)> {
        let mut marks = self.marks.borrow_mut();
        let (stamp, seen) = &mut *marks;
        *stamp = stamp.wrapping_add(1);
        if *stamp == 0 {
            seen.fill(0);
            *stamp = 1;
        }
        seen.resize(self.grid.len(), 0);
        marks
    }

    /// Floods `uav`'s region (`without` one of its cells, if given) from
    /// its first cell until the step's budget is spent; returns whether the
    /// region is connected once the flood is over (`None` while it goes
    /// on). The same answer as [`Balanced::region_connected`]; without a
    /// cell, an empty region counts as broken (nothing would be left).
    fn flood_slice(&mut self, uav: UavId, without: Option<CellId>, flood: &mut Option<Flood>) -> Option<bool> {
        let region = &self.tours[uav as usize];
        let cells = region.len().saturating_sub(1) - usize::from(without.is_some());
        let state = if let Some(state) = flood {
            state
        } else {
            let Some(&first) = region.iter().skip(1).find(|&&c| Some(c) != without) else {
                return Some(without.is_none());
            };
            let mut marks = self.fresh_marks();
            let (stamp, seen) = &mut *marks;
            seen[first as usize] = *stamp;
            let stamp = *stamp;
            drop(marks);
            flood.insert(Flood { stamp, stack: vec![first], found: 1 })
        };
        let mut marks = self.marks.borrow_mut();
        let seen = &mut marks.1;
        while let Some(c) = state.stack.pop() {
            for nb in self.grid.neighbours(c) {
                if Some(nb) != without
                    && self.assignment.owner[nb as usize] == Some(uav)
                    && seen[nb as usize] != state.stamp
                {
                    seen[nb as usize] = state.stamp;
                    state.found += 1;
                    state.stack.push(nb);
                }
            }
            self.meter.add(8);
            if self.meter.spent() && !state.stack.is_empty() {
                return None;
            }
        }
        let connected = state.found == cells;
        *flood = None;
        Some(connected)
    }

    /// Whether `uav`'s connected region stays connected without `cell`
    /// ([`RingFlood`]), until the step's budget is spent (`None` while the
    /// searches go on): the same answer as a flood of the region without it.
    fn ring_flood_slice(&mut self, uav: UavId, cell: CellId, flood: &mut Option<RingFlood>) -> Option<bool> {
        let state = if let Some(state) = flood {
            state
        } else {
            let ring: Vec<CellId> =
                self.grid.neighbours(cell).filter(|&nb| self.assignment.owner[nb as usize] == Some(uav)).collect();
            if ring.len() <= 1 {
                // Nothing to join: the rest hangs on the one neighbour (or is empty).
                return Some(!ring.is_empty());
            }
            let mut marks = self.fresh_marks();
            let (stamp, seen) = &mut *marks;
            let stamp = *stamp;
            let mut labels = self.labels.borrow_mut();
            labels.resize(self.grid.len(), 0);
            for (k, &c) in ring.iter().enumerate() {
                seen[c as usize] = stamp;
                labels[c as usize] = k as u8;
            }
            drop((marks, labels));
            let n = ring.len();
            flood.insert(RingFlood {
                stamp,
                stacks: ring.iter().map(|&c| vec![c]).collect(),
                parent: (0..n).collect(),
                groups: n,
                next: 0,
            })
        };
        let mut marks = self.marks.borrow_mut();
        let seen = &mut marks.1;
        let mut labels = self.labels.borrow_mut();
        loop {
            let k = state.next;
            state.next = (state.next + 1) % state.stacks.len();
            let Some(c) = state.stacks[k].pop() else { continue };
            for nb in self.grid.neighbours(c) {
                if nb == cell || self.assignment.owner[nb as usize] != Some(uav) {
                    continue;
                }
                if seen[nb as usize] != state.stamp {
                    seen[nb as usize] = state.stamp;
                    labels[nb as usize] = k as u8;
                    state.stacks[k].push(nb);
                    continue;
                }
                let (a, b) = (state.find(k), state.find(labels[nb as usize] as usize));
                if a != b {
                    state.parent[a] = b;
                    state.groups -= 1;
                    if state.groups == 1 {
                        *flood = None;
                        return Some(true);
                    }
                }
            }
            self.meter.add(8);
            if state.stacks[k].is_empty() && state.closed(k) {
                *flood = None;
                return Some(false);
            }
            if self.meter.spent() {
                return None;
            }
        }
    }

    /// Whether `uav`'s cells form one connected region.
    fn region_connected(&self, uav: UavId) -> bool {
        let region = &self.tours[uav as usize][1..];
        let Some(&first) = region.first() else { return true };
        let mut marks = self.fresh_marks();
        let (stamp, seen) = &mut *marks;
        let stamp = *stamp;
        seen[first as usize] = stamp;
        let mut found = 1;
        let mut stack = vec![first];
        while let Some(c) = stack.pop() {
            for nb in self.grid.neighbours(c) {
                if self.assignment.owner[nb as usize] == Some(uav) && seen[nb as usize] != stamp {
                    seen[nb as usize] = stamp;
                    found += 1;
                    stack.push(nb);
                }
            }
        }
        found == region.len()
    }

    /// Keeps the boundary counts and lists right as `cell` goes from `from` to `to`.
    fn move_boundary(&mut self, cell: CellId, from: UavId, to: UavId) {
        let mut own = 0;
        for nb in self.grid.neighbours(cell) {
            let Some(x) = self.assignment.owner[nb as usize] else { continue };
            let before = u8::from(x != from);
            let after = u8::from(x != to);
            own += after;
            let c = &mut self.others[nb as usize];
            *c = *c - before + after;
            if *c > 0 {
                self.boundary[x as usize].insert(nb);
            } else {
                self.boundary[x as usize].remove(&nb);
            }
        }
        self.others[cell as usize] = own;
        self.boundary[from as usize].remove(&cell);
        if own > 0 {
            self.boundary[to as usize].insert(cell);
        }
    }

    fn apply(&mut self, t: Transfer) {
        let from = t.from as usize;
        let to = t.to as usize;
        let k = self.position[t.cell as usize] as usize;
        let (giver, taker) = (&self.tours[from], &self.tours[to]);
        self.changed[from].extend([giver[k - 1], giver[(k + 1) % giver.len()]]);
        self.changed[to].extend([t.cell, taker[t.after], taker[(t.after + 1) % taker.len()]]);
        self.tours[from].remove(k);
        self.tours[to].insert(t.after + 1, t.cell);
        self.assignment.owner[t.cell as usize] = Some(t.to);
        self.move_boundary(t.cell, t.from, t.to);
        // A cell may join the pieces of a region.
        let check_connected = !self.connected[to];
        self.settle = Some(Settle { uavs: [from, to], part: 0, next: 0, total: 0.0, check_connected });
        self.dirty[from] = true;
        self.dirty[to] = true;
        self.moves += 1;
        self.meter.add(UNITS_QUERY);
        self.settle_slice();
    }

    /// Works on the last transfer's bookkeeping ([`Settle`]) until it is
    /// done (true) or the budget is spent; nothing reads the lengths,
    /// positions or connectivity before it is done.
    fn settle_slice(&mut self) -> bool {
        let Some(mut s) = self.settle.take() else { return true };
        while s.part < 4 {
            if self.meter.spent() {
                self.settle = Some(s);
                return false;
            }
            let u = s.uavs[s.part / 2];
            let tour = &self.tours[u];
            let m = tour.len();
            let until = (s.next + SETTLE_PER_CHECK).min(m);
            if s.part % 2 == 0 {
                if m >= 2 {
                    for k in s.next..until {
                        s.total += self.grid.distance_m(tour[k], tour[(k + 1) % m]);
                    }
                }
                if until == m {
                    self.lengths[u] = if m < 2 { 0.0 } else { s.total };
                    s.total = 0.0;
                }
            } else {
                for (k, &c) in tour.iter().enumerate().take(until).skip(s.next.max(1)) {
                    self.position[c as usize] = k as u32;
                }
            }
            self.meter.add(4 * (until - s.next) as u64);
            s.next = until;
            if until == m {
                s.part += 1;
                s.next = 0;
            }
        }
        if s.check_connected {
            let to = s.uavs[1];
            self.connected[to] = self.region_connected(to as UavId);
        }
        true
    }

    /// Starts the search for a move that shortens the longest mission: the
    /// longest one gives (ties: lowest UAV).
    fn start_shrink(&self) -> Search {
        let longest = self.longest();
        let eps = self.eps;
        let top = (0..self.lengths.len()).find(|&u| self.time_now(u) >= longest - eps).unwrap_or(0) as UavId;
        self.start_search(top, Goal::Shrink)
    }

    /// The polish rule, for one UAV's turn in the polish sweep (each UAV in
    /// turn, the sweep started when the longest mission was `longest`): a
    /// move counts when it shortens the sum of the two tours without making
    /// either longer than the longest (balancing lengths), or, balancing
    /// mission times, without making the longer of the two missions longer:
    /// a faster UAV's missions are cheaper per cell, and filling it up to
    /// the longest would only take away the slack the next pass balances
    /// with.
    fn polish_accepts(&self, longest: f64, from_t: f64, to_t: f64, from_old: f64, to_old: f64) -> bool {
        let cap = if self.by_length { longest } else { from_old.max(to_old) };
        from_t + to_t < from_old + to_old - self.eps && from_t.max(to_t) <= cap + self.eps
    }

    /// Ends a pass: the next one if it changed something, else the end of the run.
    fn end_pass(&mut self, polished: bool) -> Phase {
        self.passes += 1;
        let changed = self.dirty.iter().any(|&d| d);
        // Focused passes cost a few of their tours' points each: more of them.
        let most = if self.grid.len() > FOCUSED_FROM_CELLS { MAX_FOCUSED_PASSES } else { MAX_PASSES };
        if (changed || polished) && self.passes < most && self.moves < self.max_moves {
            self.optimise(false, Then::Balance)
        } else if !self.by_length && changed {
            self.optimise(false, Then::Finish)
        } else {
            self.finish()
        }
    }

    fn progress(&self) -> Progress {
        let total = self.grid.len().saturating_sub(1 + self.assignment.uavs());
        match &self.phase {
            Phase::Seed(seed) => seed.progress_now(),
            _ => Progress { done: total, total },
        }
    }

    /// The makespan of the plan's tours in optimally split sorties, as
    /// measured when they were last optimised (+∞ balancing lengths).
    fn measured_makespan(&self) -> f64 {
        if self.by_length { f64::INFINITY } else { self.best_makespan }
    }

    /// Keeps the best assignment (balancing mission times), then starts the
    /// route search where it applies, or hands the result over.
    fn finish(&mut self) -> Phase {
        if !self.by_length
            && let Some((makespan, owner, tours)) = self.best.take()
        {
            self.assignment.owner = owner;
            self.tours = tours;
            self.best_makespan = makespan;
        }
        let applies = self.routes
            && self.grid.len() <= ROUTES_UP_TO_CELLS
            && self.tours.len() >= 2
            && self.tours.len() == self.uavs.len()
            && !self.uavs.iter().any(Uav::limited);
        if !applies {
            self.hand_over();
            return Phase::Done;
        }
        let rates = self
            .uavs
            .iter()
            .enumerate()
            .map(|(k, u)| match (self.by_length, u.wind) {
                (true, _) => (1.0, 0.0),
                (false, None) => (1.0 / u.speed_mps, u.hover_s),
                (false, Some(_)) => (self.rates[k].get(), u.hover_s),
            })
            .collect();
        let ruins = super::routes::ruins_for(self.grid.len(), self.tours.len());
        let tours = std::mem::take(&mut self.tours);
        let starts = self.assignment.starts.clone();
        Phase::Routes(Box::new(
            RouteSearch::new(Arc::clone(&self.grid), &self.assignment.depots, tours, &starts, rates, self.eps)
                .with_ruins(ruins),
        ))
    }

    /// Ends the route search: its tours and owners become the result (for
    /// a fleet without an endurance the costs are the mission times).
    fn end_routes(&mut self, search: RouteSearch) {
        let makespan = search.costs().iter().copied().fold(0.0, f64::max);
        self.tours = search.into_tours();
        for (u, tour) in self.tours.iter().enumerate() {
            for &c in tour.iter().skip(1) {
                self.assignment.owner[c as usize] = Some(u as UavId);
            }
        }
        if !self.by_length {
            self.best_makespan = makespan;
        }
        self.hand_over();
    }

    /// A step of the route search, and what follows it.
    fn routes_step(&mut self, mut search: Box<RouteSearch>) -> Phase {
        if !search.step(&mut self.meter) {
            return Phase::Routes(search);
        }
        self.end_routes(*search);
        Phase::Done
    }

    /// Hands the result over: the counters and the tours.
    fn hand_over(&mut self) {
        self.assignment.stats.rounds = self.passes;
        self.assignment.stats.switches = self.moves;
        self.assignment.tours_hint = Some(std::mem::take(&mut self.tours));
    }

    /// The next phase after a step of `phase`.
    fn advance(&mut self, phase: Phase) -> Phase {
        if !self.settle_slice() {
            return phase;
        }
        match phase {
            Phase::Seed(mut seed) => {
                let before = seed.work();
                // Running to the end natively, the seed plays on every core.
                let step = if self.parallel { Step::Done(seed.run_to_end()) } else { seed.step() };
                self.meter.add(seed.work() - before);
                let a = match step {
                    Step::Done(a) => a,
                    Step::Running(_) if seed.is_finished() => seed.take_assignment(),
                    Step::Running(_) => return Phase::Seed(seed),
                };
                crate::step::retire(seed);
                self.assignment = Assignment { stats: super::AssignStats::default(), ..a };
                let limited = self.uavs.iter().any(Uav::limited);
                Phase::Reach(Sliced::new(if limited { self.grid.len() } else { 0 }))
            }
            Phase::Reach(mut slice) => {
                let (grid, uavs, assignment) = (&self.grid, &self.uavs, &mut self.assignment);
                let mut moved = 0;
                let over = slice.run(&mut self.meter, 8, |c| {
                    moved += usize::from(sortie::reassign_cell(grid, assignment, uavs, c as CellId));
                });
                self.assignment.stats.reassigned += moved;
                if over { self.optimise(true, Then::Boundary) } else { Phase::Reach(slice) }
            }
            Phase::Optimise(mut job) => {
                if !self.optimise_slice(&mut job, self.parallel) {
                    return Phase::Optimise(job);
                }
                match job.then {
                    Then::Boundary => self.build_boundary(),
                    Then::Balance => Phase::Balance(None),
                    Then::Finish => self.finish(),
                }
            }
            Phase::Boundary(mut slice, mut flood) => {
                if self.boundary_slice(&mut slice, &mut flood) {
                    Phase::Balance(None)
                } else {
                    Phase::Boundary(slice, flood)
                }
            }
            Phase::Balance(mut search) => loop {
                if self.moves >= self.max_moves {
                    return self.end_pass(false);
                }
                let mut current = search.take().unwrap_or_else(|| Box::new(self.start_shrink()));
                self.meter.add(self.searched.take());
                match self.search_slice(&mut current) {
                    Searched::Going => return Phase::Balance(Some(current)),
                    Searched::Over(Some(t)) => {
                        self.apply(t);
                        if self.settle.is_some() {
                            return Phase::Balance(None);
                        }
                    }
                    // The pass is over: one polish sweep.
                    Searched::Over(None) => {
                        return Phase::Polish { next: 0, moved: false, longest: self.longest(), search: None };
                    }
                }
                if self.meter.spent() {
                    return Phase::Balance(None);
                }
            },
            Phase::Polish { mut next, mut moved, longest, mut search } => {
                while next < self.lengths.len() && !self.meter.spent() {
                    let mut current = search
                        .take()
                        .unwrap_or_else(|| Box::new(self.start_search(next as UavId, Goal::Polish { longest })));
                    self.meter.add(self.searched.take());
                    match self.search_slice(&mut current) {
                        Searched::Going => {
                            search = Some(current);
                            break;
                        }
                        Searched::Over(found) => {
                            if let Some(t) = found {
                                self.apply(t);
                                moved = true;
                            }
                            next += 1;
                            if self.settle.is_some() {
                                break;
                            }
                        }
                    }
                }
                if next < self.lengths.len() || self.settle.is_some() {
                    Phase::Polish { next, moved, longest, search }
                } else {
                    self.end_pass(moved)
                }
            }
            Phase::Routes(search) => self.routes_step(search),
            Phase::Done => Phase::Done,
        }
    }
}

impl StepMachine for Balanced {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        self.meter.start(STEP_WORK);
        let phase = std::mem::replace(&mut self.phase, Phase::Done);
        if matches!(phase, Phase::Done) {
            return Step::Done(self.assignment.clone());
        }
        self.phase = self.advance(phase);
        // The step that ends the run hands nothing over: `take_assignment` does.
        Step::Running(self.progress())
    }

    fn work(&self) -> u64 {
        self.meter.done
    }

    /// Runs to the end, optimising tours on every core natively (the same
    /// assignment as stepping).
    fn run_to_end(&mut self) -> Assignment {
        self.parallel = true;
        loop {
            if let Step::Done(a) = self.step() {
                return a;
            }
        }
    }
}

impl Assigner for Balanced {
    fn assignment(&self) -> &Assignment {
        match &self.phase {
            Phase::Seed(seed) => seed.assignment(),
            _ => &self.assignment,
        }
    }

    fn is_finished(&self) -> bool {
        matches!(self.phase, Phase::Done)
    }

    fn take_assignment(&mut self) -> Assignment {
        std::mem::replace(&mut self.assignment, Assignment::empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{GridSpec, Layout};

    #[test]
    fn the_route_search_gets_the_ruins_of_the_fleet() {
        let grid = Arc::new(
            Grid::new(&GridSpec { length_m: 300.0, width_m: 300.0, radius_m: 20.0, layout: Layout::Paper })
                .expect("grid"),
        );
        let sink = grid.default_sink();
        let starts = crate::starts::start_cells(&grid, sink, 4).expect("starts");
        let mut run = Balanced::new(Arc::clone(&grid), &crate::depots::Depots::single(sink, starts.len()), &starts);
        for _ in 0..100_000 {
            if let Phase::Routes(search) = &run.phase {
                assert_eq!(search.ruins_total(), super::super::routes::ruins_for(grid.len(), 4));
                return;
            }
            assert!(matches!(run.step(), Step::Running(_)), "ended without a route search");
        }
        panic!("no route search");
    }
}
