//! Cluster formation, the paper's Algorithm 1.
//!
//! Each UAV's cluster starts with its start cell. In rounds, UAV 0, 1, …, u−1
//! in turn pick one free cell among the free cells adjacent to their cluster:
//! the candidate whose minimum distance to the cells already chosen by the
//! *other* UAVs is largest (ties: lowest cell id). A UAV without a candidate
//! passes. The run stops when no cell is free. Clusters are connected by
//! construction.
//!
//! Interpretations of the printed pseudo-code, which is garbled (its inner
//! loops overwrite `tab[k]` and never compare), following the paper's prose in
//! section IV:
//! - "distance" is the Euclidean distance between cell centres; comparisons
//!   use exact integer lattice distances, so mathematical ties are real ties;
//! - the other UAVs' cells include their start cells; with a single UAV every
//!   candidate scores +∞ and the lowest id wins;
//! - the bases' cells (the paper's sink) are never free and never candidates;
//! - when a whole round passes without a pick while cells are still free,
//!   free cells adjacent to a base become candidates of every UAV (the UAVs
//!   fly from the bases); if that still leaves a round without a pick, every
//!   free cell becomes a candidate of every UAV, and stays one (the reach is
//!   never narrowed again).
//!
//! **Pieces no cluster reaches by adjacency.** A polygon area may fall apart:
//! a no-fly zone across the field, islands, a one-row strip cut by the sink.
//! Then the two fallbacks above apply: once the pieces the clusters can grow
//! in are taken, a round passes without a pick, the reach widens to "any free
//! cell", and each UAV in turn takes the free cell farthest from the other
//! UAVs' cells, wherever it lies. The far pieces are thus shared out by the
//! same max-min rule, and every cell is still assigned exactly once; a
//! cluster that spans pieces is no longer connected (its tour flies between
//! them, around the zones).
//!
//! **Turns by cost** (beyond the paper, for the balanced method's seed when
//! it balances mission times): [`ClusterFormation::by_cost`] gives the next
//! turn to the UAV whose cells so far cost least (`cost(uav, cell)`, its
//! start cell included; ties: lowest UAV) among those that still have
//! candidates; when none has, the reach widens as above.
//!
//! Data structures: each UAV's candidates sit in a max-heap (four children
//! a node) keyed by an upper bound of their score, the top scored exactly
//! before it is taken and lowered in place when it was stale
//! (the `candidates` module), against an index of the joined cells by owner
//! ([`OwnerIndex`] pyramid, queried from the level that covers the
//! score's reach). Re-scoring is incremental, since cells are only
//! ever added: an entry remembers how many cells had joined when its score
//! was exact, and the cells joined since are scanned (a few) or queried
//! (more). A cell that joins carries the other UAV's cell at its score's
//! distance (its witness); its free neighbours are scored exactly at once
//! from the other cells within `√score + 4` of it (their nearest lies
//! there). Cells whose six neighbours all belong to their UAV are never the
//! nearest of it and leave the index.
//!
//! **Two cores** (natively, running to the end, the paper's turns): every
//! round, all UAVs' candidate searches run at once, half on a second thread
//! that waits for the rounds spinning, each against the state at the
//! round's start; then the picks are made in turn order, each kept when the
//! cells joined before it in the round leave it the best (it is still free
//! and none is nearer than its score), else searched again. The same
//! choices as one turn at a time.

use std::sync::{Arc, Mutex, PoisonError, RwLock};

use super::candidates::{BOUND_ONLY, Board, COMPACT_FROM, Entry, Heap, Pick, UNITS_HEAP, UNSCORED, compact};
use super::owner_index::OwnerIndex;
use super::{Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Meter, Progress, STEP_WORK, Sliced, Step, StepMachine, UNITS_QUERY};

/// Which free cells a UAV may pick (cluster formation), or which UAV
/// coalitions a singleton counts as adjacent to (coalition formation): both
/// assigners, and their test oracles in `reference`, widen it alike after a
/// round without progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Reach {
    /// Free cells adjacent to the cluster (the paper's rule).
    Adjacent,
    /// Also free cells adjacent to a base.
    ViaSink,
    /// Any free cell.
    Anywhere,
}

impl Reach {
    /// The next wider reach.
    pub(crate) fn widen(self) -> Reach {
        match self {
            Reach::Adjacent => Reach::ViaSink,
            Reach::ViaSink | Reach::Anywhere => Reach::Anywhere,
        }
    }
}

/// The cluster formation step machine. One step is one UAV's turn, or part
/// of one when its candidate search outruns the step's budget
/// ([`crate::step::STEP_WORK`]); widening the reach to any free cell takes
/// steps of its own.
pub struct ClusterFormation {
    grid: Arc<Grid>,
    /// What the candidate searches read (written by joins only).
    board: RwLock<Board>,
    /// Each UAV's candidates.
    heaps: Vec<Mutex<Heap>>,
    turns: Turns,
    /// Areas of at least this many cells play on two cores when run to the
    /// end (natively; the browser has one thread for it).
    #[cfg(not(target_arch = "wasm32"))]
    two_cores_from: usize,
    /// A wait for the helper longer than this counts as a stall ([`STALL`]).
    #[cfg(not(target_arch = "wasm32"))]
    stall: std::time::Duration,
}

/// Everything of a run but its board and heaps: whose turn it is, the
/// assignment so far, and the counters.
struct Turns {
    assignment: Assignment,
    free_left: usize,
    total_free: usize,
    turn: usize,
    picked_this_round: bool,
    reach: Reach,
    /// Widening to "any free cell": the cells still to push into the heaps.
    widening: Option<Sliced>,
    done: bool,
    meter: Meter,
    /// Turns by cost: what each UAV's cells cost so far, and whether it is out of candidates.
    weighted: Option<Weighted>,
    /// The other UAVs' cells near the cell that joined last (kept to reuse its memory).
    shell: Vec<LatticePos>,
    /// Cells whose six neighbours all belong to their UAV (out of the index).
    enclosed: Vec<bool>,
    /// Per UAV: the heap size at which its entries are compacted next.
    compact_at: Vec<usize>,
    /// Per UAV: its cells so far (start cell included).
    counts: Vec<usize>,
    /// Whether a starved UAV may take any free cell (see
    /// [`ClusterFormation::rescuing_starved`]), and per UAV whether it did.
    rescue: bool,
    rescued: Vec<bool>,
}

/// Areas of at least this many cells play on two cores when run to the
/// end (below, a round is too short for the hand-overs to pay).
#[cfg(not(target_arch = "wasm32"))]
const TWO_CORES_FROM_CELLS: usize = 100_000;

/// A wait for the helper longer than this (a round takes tens of
/// microseconds) means that it lost its core to another thread.
#[cfg(not(target_arch = "wasm32"))]
const STALL: std::time::Duration = std::time::Duration::from_millis(1);

/// Stalls after which the two-core rounds give up for the rest of the run:
/// on a busy machine, waiting for a descheduled helper costs more than
/// the helper gains.
#[cfg(not(target_arch = "wasm32"))]
const MAX_STALLS: u32 = 64;

/// What a cell costs a UAV, for turns by cost.
pub type CellCost = Box<dyn Fn(usize, CellId) -> f64 + Send + Sync>;

/// The state of turns by cost.
struct Weighted {
    cost: CellCost,
    spent: Vec<f64>,
    blocked: Vec<bool>,
}

/// Locks `mutex`, whatever a panicking holder left (a run's state is never
/// half written by a panic that the run itself survives).
fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

impl ClusterFormation {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them a base's cell.
    pub fn new(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> ClusterFormation {
        let n = grid.len();
        let assignment = Assignment::with_starts(n, depots, starts);
        let free: Vec<bool> = (0..n).map(|c| !depots.occupies(c as CellId) && assignment.owner[c].is_none()).collect();
        let free_left = free.iter().filter(|&&f| f).count();
        let board = Board { index: OwnerIndex::new(&grid, starts.len()), joined: Vec::with_capacity(n), free };
        let mut machine = ClusterFormation {
            board: RwLock::new(board),
            heaps: (0..starts.len()).map(|_| Mutex::new(Heap::new())).collect(),
            turns: Turns {
                total_free: free_left,
                free_left,
                assignment,
                turn: 0,
                picked_this_round: false,
                reach: Reach::Adjacent,
                widening: None,
                done: false,
                meter: Meter::default(),
                weighted: None,
                shell: Vec::new(),
                enclosed: vec![false; n],
                compact_at: vec![COMPACT_FROM; starts.len()],
                counts: vec![0; starts.len()],
                rescue: false,
                rescued: vec![false; starts.len()],
            },
            grid,
            #[cfg(not(target_arch = "wasm32"))]
            two_cores_from: TWO_CORES_FROM_CELLS,
            #[cfg(not(target_arch = "wasm32"))]
            stall: STALL,
        };
        let board = machine.board.get_mut().unwrap_or_else(PoisonError::into_inner);
        for (uav, &cell) in starts.iter().enumerate() {
            let heap = machine.heaps[uav].get_mut().unwrap_or_else(PoisonError::into_inner);
            machine.turns.join(&machine.grid, board, heap, uav as UavId, cell, UNSCORED, None);
        }
        machine.turns.done = machine.turns.free_left == 0;
        machine
    }

    /// Like [`ClusterFormation::new`], with turns by `cost` (finite and
    /// positive; see the module documentation).
    pub fn by_cost(grid: Arc<Grid>, depots: &Depots, starts: &[CellId], cost: CellCost) -> ClusterFormation {
        let mut machine = ClusterFormation::new(grid, depots, starts);
        let spent = starts.iter().enumerate().map(|(u, &s)| cost(u, s)).collect();
        machine.turns.weighted = Some(Weighted { cost, spent, blocked: vec![false; starts.len()] });
        machine
    }

    /// Beyond the paper (the balanced method's seed): a UAV left without a
    /// candidate while it holds less than half the cells a UAV holds on
    /// average (walled in by a no-fly zone beside the sink and its
    /// neighbours' clusters) may from then on take any free cell, as all
    /// UAVs may after a round without a pick: it picks the free cell
    /// farthest from the other clusters, wherever it is, and grows there.
    #[must_use]
    pub fn rescuing_starved(mut self) -> ClusterFormation {
        self.turns.rescue = true;
        self
    }

    /// How far the run has come.
    pub fn progress_now(&self) -> Progress {
        self.turns.progress()
    }

    /// One weighted turn.
    fn weighted_step(&mut self) {
        let turns = &mut self.turns;
        let board = self.board.get_mut().unwrap_or_else(PoisonError::into_inner);
        let Some(w) = &turns.weighted else { return };
        let next = (0..w.spent.len())
            .filter(|&u| !w.blocked[u])
            .map(|u| (w.spent[u], u))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((_, uav)) = next else {
            turns.widen(&self.grid, board, &self.heaps);
            turns.assignment.stats.rounds += 1;
            if let Some(w) = &mut turns.weighted {
                w.blocked.iter_mut().for_each(|b| *b = false);
            }
            return;
        };
        let heap = self.heaps[uav].get_mut().unwrap_or_else(PoisonError::into_inner);
        let picked = board.best(&self.grid, heap, uav as UavId, &mut turns.meter);
        if let Pick::Cell(cell, score, witness) = picked {
            turns.join(&self.grid, board, heap, uav as UavId, cell, score, witness);
        }
        if picked == Pick::Nothing && turns.rescue_starved(board, heap, uav as UavId) {
            return;
        }
        if let Some(w) = &mut turns.weighted {
            match picked {
                Pick::Cell(cell, _, _) => w.spent[uav] += (w.cost)(uav, cell),
                Pick::Nothing => w.blocked[uav] = true,
                Pick::Pending => {}
            }
        }
    }

    /// Plays the paper's turns on two cores until the run ends or a
    /// widening to any free cell begins (see the module documentation).
    /// Returns false where the helper kept losing its core (a busy
    /// machine): the run then goes on one turn at a time, to the same end.
    #[cfg(not(target_arch = "wasm32"))]
    fn two_core_rounds(&mut self) -> bool {
        use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
        let uavs = self.heaps.len();
        let stall = self.stall;
        let (grid, board, heaps, turns) = (&*self.grid, &self.board, &self.heaps[..], &mut self.turns);
        // Per UAV: its pick, the work it took, and the other cells near it.
        let picks: Vec<Mutex<(Pick, u64, Vec<LatticePos>)>> =
            (0..uavs).map(|_| Mutex::new((Pick::Nothing, 0, Vec::new()))).collect();
        let (round, searched, stop) = (AtomicU64::new(0), AtomicU64::new(0), AtomicBool::new(false));
        let next = AtomicUsize::new(0);
        // Both threads take the next UAV to search until none is left.
        let search = || {
            let board = board.read().unwrap_or_else(PoisonError::into_inner);
            loop {
                let uav = next.fetch_add(1, Ordering::AcqRel);
                if uav >= uavs {
                    return;
                }
                let mut meter = Meter { done: 0, until: u64::MAX };
                let pick = board.best(grid, &mut lock(&heaps[uav]), uav as UavId, &mut meter);
                let mut slot = lock(&picks[uav]);
                slot.2.clear();
                if let Pick::Cell(cell, score, Some(_)) = pick {
                    meter.add(shell_of(&board, grid.lattice_pos(cell), uav as UavId, score, &mut slot.2));
                }
                (slot.0, slot.1) = (pick, meter.done);
            }
        };
        // Waits until `ready` holds, spinning (a round is tens of
        // microseconds: shorter than a sleeping thread takes to wake).
        let wait = |ready: &dyn Fn() -> bool| {
            let mut spins = 0u32;
            while !ready() {
                spins = spins.wrapping_add(1);
                if spins.is_multiple_of(4096) {
                    std::thread::yield_now();
                } else {
                    std::hint::spin_loop();
                }
            }
        };
        std::thread::scope(|scope| {
            scope.spawn(|| {
                let mut seen = 0;
                loop {
                    wait(&|| round.load(Ordering::Acquire) != seen || stop.load(Ordering::Acquire));
                    if stop.load(Ordering::Acquire) {
                        return;
                    }
                    seen = round.load(Ordering::Acquire);
                    search();
                    searched.store(seen, Ordering::Release);
                }
            });
            let (mut number, mut stalls) = (0, 0);
            while !turns.done && turns.turn == 0 && turns.widening.is_none() && stalls <= MAX_STALLS {
                number += 1;
                next.store(0, Ordering::Release);
                round.store(number, Ordering::Release);
                search();
                let waited = std::time::Instant::now();
                wait(&|| searched.load(Ordering::Acquire) == number);
                if waited.elapsed() > stall {
                    stalls += 1;
                }
                let mut board = board.write().unwrap_or_else(PoisonError::into_inner);
                let start = board.joined.len();
                for (uav, slot) in picks.iter().enumerate() {
                    let slot = lock(slot);
                    let (pick, work) = (slot.0, slot.1);
                    turns.meter.add(work);
                    let uav = uav as UavId;
                    let mut heap = lock(&heaps[uav as usize]);
                    if board.still_best(grid, uav, pick, start) {
                        if let Pick::Cell(cell, score, witness) = pick {
                            let shell = Some((&slot.2[..], start));
                            turns.join_with(grid, &mut board, &mut heap, (uav, cell, score, witness), shell);
                            turns.picked_this_round = true;
                        } else if pick == Pick::Nothing {
                            turns.rescue_starved(&board, &mut heap, uav);
                        }
                        drop(heap);
                        turns.pass(grid, &board, heaps);
                    } else {
                        if let Pick::Cell(cell, score, witness) = pick {
                            // Exact at the round's start: the search goes on from there.
                            heap.push((score, std::cmp::Reverse(cell), start as u32, witness));
                        }
                        turns.meter.start(u64::MAX);
                        let pick = board.best(grid, &mut heap, uav, &mut turns.meter);
                        drop(heap);
                        turns.play(grid, &mut board, heaps, uav, pick);
                    }
                    if turns.done || turns.turn == 0 {
                        break;
                    }
                }
            }
            stop.store(true, Ordering::Release);
            stalls <= MAX_STALLS
        })
    }
}

impl Turns {
    /// How far the run has come.
    fn progress(&self) -> Progress {
        Progress { done: self.total_free - self.free_left, total: self.total_free }
    }

    /// Gives `cell` to `uav` and makes its free neighbours candidates of
    /// `uav` (in `heap`). `score` is `cell`'s exact score, if known, and
    /// `witness` the other UAV's cell at that distance: the neighbours are
    /// then scored exactly from the other cells near `cell`; without a
    /// witness, a neighbour scores at most `(√score + 2)²` (two lattice
    /// units farther).
    #[allow(clippy::too_many_arguments)]
    fn join(
        &mut self,
        grid: &Grid,
        board: &mut Board,
        heap: &mut Heap,
        uav: UavId,
        cell: CellId,
        score: i64,
        witness: Option<LatticePos>,
    ) {
        self.join_with(grid, board, heap, (uav, cell, score, witness), None);
    }

    /// [`Turns::join`], with the other cells near `cell` already gathered
    /// (`Some((shell, start))`: when `start` cells had joined, as
    /// [`shell_of`] gathers them; the cells joined since are looked at too).
    fn join_with(
        &mut self,
        grid: &Grid,
        board: &mut Board,
        heap: &mut Heap,
        (uav, cell, score, witness): (UavId, CellId, i64, Option<LatticePos>),
        gathered: Option<(&[LatticePos], usize)>,
    ) {
        let bound = if score == UNSCORED {
            UNSCORED
        } else {
            let root = score.max(0).isqrt() + 3; // above √score + 2
            root.saturating_mul(root)
        };
        self.assignment.owner[cell as usize] = Some(uav);
        self.counts[uav as usize] += 1;
        if std::mem::take(&mut board.free[cell as usize]) {
            self.free_left -= 1;
        }
        let p = grid.lattice_pos(cell);
        board.index.insert(p, uav);
        board.joined.push((p, uav));
        // Cells whose six neighbours are all their UAV's are never the
        // nearest of it: the index forgets them.
        let enclosed = |owner: &[Option<UavId>], c: CellId| {
            let at = grid.lattice_pos(c);
            LatticePos::NEIGHBOUR_OFFSETS.iter().all(|&(dx, dy)| {
                grid.cell_at(LatticePos { hx: at.hx + dx, row: at.row + dy })
                    .is_some_and(|nb| owner[nb as usize] == Some(uav))
            })
        };
        for c in std::iter::once(cell).chain(grid.neighbours(cell)) {
            if self.assignment.owner[c as usize] == Some(uav)
                && !self.enclosed[c as usize]
                && enclosed(&self.assignment.owner, c)
            {
                self.enclosed[c as usize] = true;
                board.index.remove(grid.lattice_pos(c), uav);
            }
        }
        // With `cell`'s exact score, its free neighbours' scores are exact
        // now too: their nearest other cell lies within `√score + 4` of
        // `cell` (two units to the neighbour, at most `√score + 2` from it
        // to the witness), and those cells are all looked at.
        let mut shell = std::mem::take(&mut self.shell);
        shell.clear();
        if witness.is_some() && grid.neighbours(cell).any(|nb| board.free[nb as usize]) {
            match gathered {
                Some((near, start)) => {
                    shell.extend_from_slice(near);
                    shell.extend(board.joined[start..].iter().filter(|&&(_, o)| o != uav).map(|&(q, _)| q));
                }
                None => self.meter.add(shell_of(board, p, uav, score, &mut shell)),
            }
        }
        let now = board.joined.len() as u32;
        for nb in grid.neighbours(cell) {
            if board.free[nb as usize] {
                let q = grid.lattice_pos(nb);
                let entry: Entry = match shell.iter().map(|&s| (q.dist2(s), s)).min() {
                    Some((exact, w)) => (exact, std::cmp::Reverse(nb), now, Some(w)),
                    None => (witness.map_or(bound, |w| q.dist2(w)), std::cmp::Reverse(nb), BOUND_ONLY, witness),
                };
                heap.push(entry);
                self.meter.add(UNITS_HEAP + shell.len() as u64);
            }
        }
        self.shell = shell;
        if heap.len() > self.compact_at[uav as usize] {
            let kept = compact(heap, &board.free);
            self.meter.add(UNITS_HEAP * kept as u64);
            self.compact_at[uav as usize] = (2 * kept).max(COMPACT_FROM);
        }
    }

    /// Widens every UAV's reach after a round without a pick (to "any free
    /// cell" over the next steps, a slice of the cells each).
    fn widen(&mut self, grid: &Grid, board: &Board, heaps: &[Mutex<Heap>]) {
        self.reach = self.reach.widen();
        match self.reach {
            Reach::Adjacent => {}
            Reach::ViaSink => {
                let mut extra: Vec<CellId> = Vec::new();
                for depot in self.assignment.depots.ids() {
                    for c in grid.neighbours(depot) {
                        if board.free[c as usize] && !extra.contains(&c) {
                            extra.push(c);
                        }
                    }
                }
                for heap in heaps {
                    lock(heap).extend(extra.iter().map(|&c| (UNSCORED, std::cmp::Reverse(c), BOUND_ONLY, None)));
                }
            }
            Reach::Anywhere => self.widening = Some(Sliced::new(grid.len())),
        }
    }

    /// Pushes the next slice of free cells into every heap; returns whether
    /// the widening is over.
    fn widen_slice(&mut self, board: &Board, heaps: &mut [Mutex<Heap>]) -> bool {
        let Some(mut slice) = self.widening.take() else { return true };
        let units = UNITS_HEAP * heaps.len() as u64;
        let free = &board.free;
        let over = slice.run(&mut self.meter, units, |c| {
            if free[c] {
                for heap in heaps.iter_mut() {
                    let heap = heap.get_mut().unwrap_or_else(PoisonError::into_inner);
                    heap.push((UNSCORED, std::cmp::Reverse(c as CellId), BOUND_ONLY, None));
                }
            }
        });
        if !over {
            self.widening = Some(slice);
        }
        over
    }

    /// The rest of a turn once `uav`'s search is over: its pick joins, and
    /// the turn passes (the round ends after the last UAV, widening the
    /// reach after a round without a pick; the run ends when no cell is free).
    fn play(&mut self, grid: &Grid, board: &mut Board, heaps: &[Mutex<Heap>], uav: UavId, pick: Pick) {
        match pick {
            Pick::Cell(cell, score, witness) => {
                self.join(grid, board, &mut lock(&heaps[uav as usize]), uav, cell, score, witness);
                self.picked_this_round = true;
            }
            Pick::Nothing => {
                self.rescue_starved(board, &mut lock(&heaps[uav as usize]), uav);
            }
            Pick::Pending => return,
        }
        self.pass(grid, board, heaps);
    }

    /// With rescues on: when `uav` (without a candidate) holds less than
    /// half the average UAV's cells, and has not been rescued yet, every
    /// free cell becomes its candidate (scored when it comes to the top);
    /// returns whether that happened.
    fn rescue_starved(&mut self, board: &Board, heap: &mut Heap, uav: UavId) -> bool {
        let u = uav as usize;
        let assigned = self.total_free - self.free_left + self.counts.len();
        if !self.rescue || self.rescued[u] || self.free_left == 0 || 2 * self.counts[u] * self.counts.len() >= assigned
        {
            return false;
        }
        self.rescued[u] = true;
        let free = board.free.iter().enumerate().filter(|&(_, &f)| f);
        heap.extend(free.map(|(c, _)| (UNSCORED, std::cmp::Reverse(c as CellId), BOUND_ONLY, None)));
        self.meter.add(UNITS_HEAP * board.free.len() as u64);
        true
    }

    /// The turn passes to the next UAV (see [`Turns::play`]).
    fn pass(&mut self, grid: &Grid, board: &Board, heaps: &[Mutex<Heap>]) {
        self.turn += 1;
        if self.free_left == 0 {
            self.assignment.stats.rounds += 1;
            self.done = true;
            return;
        }
        if self.turn == self.assignment.uavs() {
            self.turn = 0;
            self.assignment.stats.rounds += 1;
            if !self.picked_this_round {
                self.widen(grid, board, heaps);
            }
            self.picked_this_round = false;
        }
    }
}

/// Gathers into `shell` the other UAVs' cells within `√score + 4` of the
/// cell at `p` (`uav`'s pick, of exact `score`), among which lies the
/// nearest of each of its neighbours; returns the work done.
fn shell_of(board: &Board, p: LatticePos, uav: UavId, score: i64, shell: &mut Vec<LatticePos>) -> u64 {
    let root = score.max(0).isqrt() + 5; // above √score + 4
    board.index.others_within(p, uav, root.saturating_mul(root), shell);
    UNITS_QUERY + shell.len() as u64
}

impl StepMachine for ClusterFormation {
    type Output = Assignment;

    fn work(&self) -> u64 {
        self.turns.meter.done
    }

    fn step(&mut self) -> Step<Assignment> {
        if self.turns.done {
            return Step::Done(self.turns.assignment.clone());
        }
        self.turns.meter.start(STEP_WORK);
        let board = self.board.get_mut().unwrap_or_else(PoisonError::into_inner);
        if !self.turns.widen_slice(board, &mut self.heaps) {
            return Step::Running(self.turns.progress());
        }
        if self.turns.weighted.is_some() {
            self.weighted_step();
            if self.turns.free_left == 0 {
                self.turns.done = true;
            }
            return Step::Running(self.turns.progress());
        }
        let uav = self.turns.turn as UavId;
        let heap = self.heaps[uav as usize].get_mut().unwrap_or_else(PoisonError::into_inner);
        let pick = board.best(&self.grid, heap, uav, &mut self.turns.meter);
        self.turns.play(&self.grid, board, &self.heaps, uav, pick);
        Step::Running(self.turns.progress())
    }

    /// Runs to the end; natively, the paper's turns on two cores (the same
    /// assignment as stepping).
    fn run_to_end(&mut self) -> Assignment {
        loop {
            #[cfg(not(target_arch = "wasm32"))]
            if !self.turns.done
                && self.turns.turn == 0
                && self.turns.weighted.is_none()
                && self.turns.widening.is_none()
                && self.heaps.len() >= 2
                && self.turns.assignment.owner.len() >= self.two_cores_from
            {
                if !self.two_core_rounds() {
                    self.two_cores_from = usize::MAX;
                }
                continue;
            }
            if let Step::Done(assignment) = self.step() {
                return assignment;
            }
        }
    }
}

impl Assigner for ClusterFormation {
    fn assignment(&self) -> &Assignment {
        &self.turns.assignment
    }

    fn is_finished(&self) -> bool {
        self.turns.done
    }

    fn take_assignment(&mut self) -> Assignment {
        std::mem::replace(&mut self.turns.assignment, Assignment::empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{GridSpec, Layout};

    /// The rounds on two cores make the choices of one turn at a time
    /// (the threshold lowered so that a small area plays them).
    #[test]
    fn two_core_rounds_pick_what_single_turns_pick() {
        for (side, uavs) in [(2000.0, 16), (1500.0, 5), (900.0, 2)] {
            let spec = GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper };
            let grid = Arc::new(Grid::new(&spec).expect("grid"));
            let sink = grid.default_sink();
            let starts = crate::starts::start_cells(&grid, sink, uavs).expect("starts");
            let mut parallel =
                ClusterFormation::new(Arc::clone(&grid), &crate::depots::Depots::single(sink, starts.len()), &starts);
            parallel.two_cores_from = 0;
            let together = parallel.run_to_end();
            let mut stepped =
                ClusterFormation::new(Arc::clone(&grid), &crate::depots::Depots::single(sink, starts.len()), &starts);
            let one_by_one = loop {
                if let Step::Done(a) = stepped.step() {
                    break a;
                }
            };
            assert_eq!(together.owner, one_by_one.owner, "{side} m, {uavs} UAVs");
            assert_eq!(together.stats, one_by_one.stats, "{side} m, {uavs} UAVs");
            // Every wait a stall: the rounds give up after MAX_STALLS of
            // them and the run ends one turn at a time, to the same end.
            let mut giving_up =
                ClusterFormation::new(Arc::clone(&grid), &crate::depots::Depots::single(sink, starts.len()), &starts);
            (giving_up.two_cores_from, giving_up.stall) = (0, std::time::Duration::ZERO);
            let given_up = giving_up.run_to_end();
            assert_eq!(giving_up.two_cores_from, usize::MAX, "{side} m, {uavs} UAVs: the rounds never gave up");
            assert_eq!(given_up.owner, one_by_one.owner, "{side} m, {uavs} UAVs (given up)");
            assert_eq!(given_up.stats, one_by_one.stats, "{side} m, {uavs} UAVs (given up)");
        }
    }
}
