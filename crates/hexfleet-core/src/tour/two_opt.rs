//! 2-opt local search (Croes 1958) with radius-complete candidate sets and
//! don't-look bits.
//!
//! A 2-opt move removes two tour edges `(a, b)`, `(c, d)` and reconnects the
//! tour as `(a, c)`, `(b, d)`. Any improving move has one new edge shorter than
//! the removed edge it touches, so looking, from every point `a`, at the
//! points `c` closer to `a` than `a`'s successor (and, symmetrically, than its
//! predecessor) finds every improving move. Those candidates come from a
//! bucket grid. Points whose edges did not change are not looked at again
//! (don't-look bits); when the queue runs dry, a full sweep over every point
//! either finds a move or proves that none is left, so a finished tour is a
//! true 2-opt local optimum.
//!
//! With Or-opt enabled ([`TwoOpt::with_or_opt`]), a point may also start a
//! segment of 1–3 points that moves, in either orientation, between two
//! neighbouring points elsewhere; the insertion places come from each
//! segment end's 10 nearest points (neighbour lists).
//!
//! Segment reversals take the shorter side of the cycle. Typical cost on
//! lattice tours is close to linear in the number of points.

use std::collections::VecDeque;
use std::sync::Arc;

use glam::DVec2;

use crate::area::flown::AreaGrid;
use crate::grid::CellId;
use crate::spatial::BucketGrid;
use crate::step::{Meter, UNITS_QUERY};
use crate::wind::Stretch;

/// Flown distances between a tour's points, where they differ from straight
/// ones: point `i` is cell `ids[i]` of a polygon area's grid. Candidate
/// points still come from straight-line neighbourhoods, which is exact for
/// 2-opt: a flown distance is never shorter than the straight one.
///
/// Each point's clearance (its distance to the nearest zone) is copied in,
/// so the common case, a leg far from every zone, is decided from the
/// search's own arrays.
#[derive(Clone)]
pub struct Metric {
    area: Arc<AreaGrid>,
    ids: Arc<[CellId]>,
    clearance: Vec<f64>,
    /// In a wind, the plane's stretch ([`crate::wind`]): distances are
    /// then the stretched lengths of the flown legs.
    stretch: Option<Stretch>,
}

impl std::fmt::Debug for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Metric").field("points", &self.ids.len()).finish_non_exhaustive()
    }
}

impl Metric {
    /// Flown distances between the cells `ids` of `area`'s grid.
    pub fn new(area: Arc<AreaGrid>, ids: Arc<[CellId]>) -> Metric {
        let clearance = ids.iter().map(|&c| area.clearance_m(c)).collect();
        Metric { area, ids, clearance, stretch: None }
    }

    /// Like [`Metric::new`], with each point's clearance already looked up
    /// (`clearance[i]` of cell `ids[i]`).
    pub fn with_clearance(area: Arc<AreaGrid>, ids: Arc<[CellId]>, clearance: Vec<f64>) -> Metric {
        Metric { area, ids, clearance, stretch: None }
    }

    /// The same metric over points stretched by `stretch` (a wind's).
    #[must_use]
    pub fn stretched(mut self, stretch: Option<Stretch>) -> Metric {
        self.stretch = stretch;
        self
    }

    /// Flown distance between points `a` and `b`, `straight` metres apart
    /// (stretched metres in a wind: never less than the true straight
    /// distance, so the clearance test stays safe).
    pub fn distance(&self, a: u32, b: u32, straight: f64) -> f64 {
        if self.clearance[a as usize] + self.clearance[b as usize] > straight {
            return straight;
        }
        let (ca, cb) = (self.ids[a as usize], self.ids[b as usize]);
        let Some(stretch) = &self.stretch else { return self.area.distance_m(ca, cb) };
        let mut at = stretch.apply(self.area.point(ca));
        let mut length = 0.0;
        for bend in self.area.leg_bends(ca, cb) {
            let next = stretch.apply(bend);
            length += at.distance(next);
            at = next;
        }
        length + at.distance(stretch.apply(self.area.point(cb)))
    }
}

/// Gains below this many metres are treated as no gain (rounding noise).
pub const MIN_GAIN_M: f64 = 1e-7;

/// Neighbours per point for Or-opt insertion places.
const OR_NEIGHBOURS: usize = 10;
/// Most slots an Or-opt shift may rewrite in a run with kicks (a shift is
/// one operation; the paper's settings keep every shift).
const OR_MAX_WRITES: usize = 4096;
/// Longest segment an Or-opt move shifts.
const OR_MAX_SEGMENT: usize = 3;

/// A point's Or-opt neighbour list: its nearest points, nearest first,
/// then `u32::MAX` for no point (one flat array for a tour, not an allocation a
/// point).
pub type OrList = [u32; OR_NEIGHBOURS];
/// The filler of an [`OrList`] with fewer points.
const NO_POINT: u32 = u32::MAX;
/// Work units of a point's Or-opt search: each segment length, from both
/// ends, each neighbour, both sides of it.
const OR_UNITS: u64 = (OR_MAX_SEGMENT * 2 * OR_NEIGHBOURS * 2) as u64;

/// An improving move.
#[derive(Debug, Clone, Copy)]
enum Move {
    /// 2-opt: reverse the tour between two positions (inclusive).
    Reverse {
        /// Length saved.
        gain: f64,
        /// First position.
        from: usize,
        /// Last position.
        to: usize,
    },
    /// Or-opt: move the segment of `len` points starting at position `start`
    /// to just after point `after`, reversed or not.
    Shift {
        /// Length saved.
        gain: f64,
        /// First position of the segment.
        start: usize,
        /// Points in the segment.
        len: usize,
        /// The point the segment follows afterwards.
        after: u32,
        /// Whether the segment is reversed.
        reversed: bool,
    },
}

impl Move {
    fn gain(self) -> f64 {
        match self {
            Move::Reverse { gain, .. } | Move::Shift { gain, .. } => gain,
        }
    }
}

/// A 2-opt run over a closed tour of points.
#[derive(Debug, Clone)]
pub struct TwoOpt {
    points: Vec<DVec2>,
    /// The tour, rotated: tour position `i` is `order[(i + base) % n]`, so
    /// a move that rotates the whole tour changes `base` instead of every slot.
    order: Vec<u32>,
    base: usize,
    /// Each point's slot in `order`.
    pos: Vec<u32>,
    buckets: BucketGrid,
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    sweeping: bool,
    moved_in_sweep: bool,
    moves: usize,
    done: bool,
    /// Or-opt neighbour lists (empty when Or-opt is off).
    neighbours: Vec<OrList>,
    /// Flown distances, when they differ from straight ones.
    metric: Option<Metric>,
    /// A 2-opt reversal under way: long ones go on over several steps.
    reversal: Option<Reversal>,
    /// A point's search under way: a long leg's 2-opt radius covers many
    /// buckets, scanned over several steps.
    scan: Option<Scan>,
    /// A sweep's refill under way: the tour positions copied into the
    /// queue so far.
    refill: Option<usize>,
    /// Perturbation after the first local optimum (none: plain local search).
    kicks: Option<Kicks>,
    /// Searching from some points only, with no sweep at the end
    /// ([`TwoOpt::focused_on`]).
    focused: bool,
    /// A kick site's leg is longer than this many times the way to its
    /// nearest point ([`TwoOpt::with_site_slack`]; 1 on the plain plane).
    site_slack: f64,
    /// Most rounds of kicks ([`KICK_ROUNDS`]; one on a stretched plane).
    kick_rounds: u32,
    /// Kicks of a round per site ([`KICKS_PER_SITE`]; fewer on a stretched plane).
    kicks_per_site: u64,
}

/// Iterated local search: from a local optimum, a kick moves a short
/// stretch of the tour elsewhere (a 3-opt move no 2-opt or Or-opt move
/// undoes); the local search then settles from the kick's six endpoints
/// only. A kick that leaves the tour no shorter is undone from its journal.
///
/// Kicks go where the tour can get shorter: at its *sites*, the points
/// whose leg to their successor is longer than the way to their nearest
/// point (on a lattice, every leg but the sink's is as short as a leg can
/// be elsewhere, so a tour is longer than another only by such legs).
/// A round collects the sites, then makes [`KICKS_PER_SITE`] kicks per site
/// (at least [`KICKS_SMALL`] per point, up to [`KICKS_SMALL_MAX`], on
/// small tours); rounds go on while the last one kept a kick, at most
/// [`KICK_ROUNDS`].
#[derive(Debug, Clone)]
struct Kicks {
    /// Kicks still to make in this round.
    left: u64,
    /// The round's sites.
    sites: Vec<u32>,
    /// The tour positions looked at so far while collecting the sites.
    collecting: Option<usize>,
    /// Rounds begun.
    round: u32,
    /// Kicks kept before this round.
    kept_before: u64,
    /// The generator's state (the same kicks on every run).
    rng: u64,
    /// Whether a kick is settling: every write is journaled meanwhile.
    active: bool,
    /// The kick's cost plus every settling move's, so far (negative: shorter).
    delta: f64,
    /// `(slot, point it held)` for every write since the kick, oldest first.
    journal: Vec<(u32, u32)>,
    /// The tour's rotation before the kick.
    base: usize,
    /// Kicks kept so far.
    kept: u64,
    /// Whether the final sweep (proving a 2-opt local optimum) has begun.
    finishing: bool,
}

/// The longest stretch a kick moves.
const KICK_STRETCH: u64 = 30;
/// Kicks of a round per site.
const KICKS_PER_SITE: u64 = 24;
/// Kicks of a round per point, at least, on small tours...
const KICKS_SMALL: u64 = 50;
/// ...up to this many...
const KICKS_SMALL_MAX: u64 = 1000;
/// ...on tours of at most this many points.
const KICKS_SMALL_UPTO: usize = 2000;
/// Most rounds of kicks.
const KICK_ROUNDS: u32 = 3;
/// Tour positions looked at between two looks at the meter while
/// collecting sites.
const SITES_PER_CHECK: usize = 4096;
/// Most slots a kick that moves a stretch far along the tour may rewrite
/// (beyond, it exchanges neighbouring stretches instead).
const KICK_MAX_WRITES: usize = 1024;
/// Work units of a kick's choice and journal handling.
const KICK_UNITS: u64 = 4 * UNITS_QUERY;

/// The 2-opt search from point `a`, its candidates' buckets scanned up to
/// `next` ([`BucketGrid::scan_near`]), and the best move found so far.
#[derive(Debug, Clone, Copy)]
struct Scan {
    a: u32,
    next: usize,
    best: Option<Move>,
}

/// Tour positions a refill copies between two looks at the meter.
const REFILL_PER_CHECK: usize = 4096;

/// A 2-opt reversal in progress: positions `from..=to` (`len` points), the
/// first `next` swaps made; when it ends, `ends` and then `then` are queued.
#[derive(Debug, Clone, Copy)]
struct Reversal {
    from: usize,
    to: usize,
    len: usize,
    next: usize,
    ends: [u32; 4],
    then: u32,
}

/// Swaps a reversal makes between two looks at the meter.
const SWAPS_PER_CHECK: usize = 1024;

impl TwoOpt {
    /// Starts from the closed tour `order` (a permutation of `0..points.len()`).
    pub fn new(points: Vec<DVec2>, order: Vec<u32>, bucket_m: f64) -> TwoOpt {
        let buckets = BucketGrid::new(&points, bucket_m);
        TwoOpt::with_buckets(points, order, buckets)
    }

    /// Like [`TwoOpt::new`], with the points already binned into `buckets`.
    pub fn with_buckets(points: Vec<DVec2>, order: Vec<u32>, buckets: BucketGrid) -> TwoOpt {
        let mut pos = vec![0; points.len()];
        for (i, &p) in order.iter().enumerate() {
            pos[p as usize] = i as u32;
        }
        TwoOpt::with_positions(points, order, pos, buckets)
    }

    /// Like [`TwoOpt::with_buckets`], with each point's position in `order`
    /// already known (`pos[order[i]] = i`).
    pub fn with_positions(points: Vec<DVec2>, order: Vec<u32>, pos: Vec<u32>, buckets: BucketGrid) -> TwoOpt {
        let n = points.len();
        debug_assert!(order.iter().enumerate().all(|(i, &p)| pos[p as usize] as usize == i));
        // The first queue holds every point in tour order, as a sweep's
        // refill does (it is one, made over the first steps): when it ends
        // without a move the tour is a local optimum already, and no second
        // sweep is needed to prove it.
        TwoOpt {
            points,
            order,
            base: 0,
            pos,
            buckets,
            queue: VecDeque::with_capacity(n),
            queued: vec![false; n],
            sweeping: true,
            moved_in_sweep: false,
            moves: 0,
            done: n < 4,
            neighbours: Vec::new(),
            metric: None,
            reversal: None,
            scan: None,
            refill: Some(0),
            kicks: None,
            focused: false,
            site_slack: 1.0,
            kick_rounds: KICK_ROUNDS,
            kicks_per_site: KICKS_PER_SITE,
        }
    }

    /// Kick sites are the points whose leg is longer than `slack` times
    /// the way to their nearest point. On a lattice stretched along the
    /// wind by `f` ([`crate::wind::Stretch`]) a leg to a neighbour is up to
    /// `f` times the nearest one: with `slack = f` the sites stay the legs
    /// that skip over cells, as on the plain lattice, instead of every leg
    /// along the wind. A stretched plane's tours have many more sites (its
    /// lattice has no ties between directions), so it kicks a quarter as
    /// often per site, in one round: at 100,000 cells that keeps the kicks'
    /// time near the plain lattice's for most of their gain.
    #[must_use]
    pub fn with_site_slack(mut self, slack: f64) -> TwoOpt {
        self.site_slack = slack.max(1.0);
        if slack > 1.0 {
            self.kick_rounds = 1;
            self.kicks_per_site = KICKS_PER_SITE / 4;
        }
        self
    }

    /// Searches from `points` only (queued in that order, and then the
    /// points each move touches), and ends when the queue runs dry: no sweep
    /// proves the tour a local optimum. For a tour that was one before a few
    /// changes around these points, where a full search would look at every
    /// point twice to find the same few moves.
    #[must_use]
    pub fn focused_on(mut self, points: &[u32]) -> TwoOpt {
        self.refill = None;
        self.sweeping = false;
        self.focused = true;
        for &p in points {
            if (p as usize) < self.points.len() {
                self.enqueue(p);
            }
        }
        self
    }

    /// Goes on from the first local optimum with iterated local search
    /// (its generator seeded with `seed`), then proves the result a local
    /// optimum with a last sweep.
    #[must_use]
    pub fn with_kicks(mut self, seed: u64) -> TwoOpt {
        if self.points.len() >= 8 {
            let rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            self.kicks = Some(Kicks {
                left: 0,
                sites: Vec::new(),
                collecting: None,
                round: 0,
                kept_before: 0,
                rng,
                active: false,
                delta: 0.0,
                journal: Vec::new(),
                base: 0,
                kept: 0,
                finishing: false,
            });
        }
        self
    }

    /// Kicks kept so far (they made the tour shorter).
    pub fn kicks_kept(&self) -> u64 {
        self.kicks.as_ref().map_or(0, |k| k.kept)
    }

    /// Measures legs with `metric` (flown distances) from now on.
    #[must_use]
    pub fn with_metric(mut self, metric: Option<Metric>) -> TwoOpt {
        self.metric = metric;
        self
    }

    /// Like [`TwoOpt::new`], with Or-opt segment moves as well.
    pub fn with_or_opt(points: Vec<DVec2>, order: Vec<u32>, bucket_m: f64) -> TwoOpt {
        let mut run = TwoOpt::new(points, order, bucket_m);
        if run.wants_or_opt_lists() {
            let lists = (0..run.points.len() as u32).map(|i| run.or_opt_list(i)).collect();
            run.set_or_opt_lists(lists);
        }
        run
    }

    /// Whether Or-opt can work on this many points (with fewer than 5, no
    /// segment has room to move).
    pub fn wants_or_opt_lists(&self) -> bool {
        self.points.len() >= 5
    }

    /// Point `i`'s Or-opt neighbour list: its nearest points.
    pub fn or_opt_list(&self, i: u32) -> OrList {
        let mut list = [NO_POINT; OR_NEIGHBOURS];
        for (slot, p) in list.iter_mut().zip(self.buckets.nearest_k(&self.points, i, OR_NEIGHBOURS)) {
            *slot = p;
        }
        list
    }

    /// Turns Or-opt on with `lists[i]`, point `i`'s [`TwoOpt::or_opt_list`].
    pub fn set_or_opt_lists(&mut self, lists: Vec<OrList>) {
        self.neighbours = lists;
    }

    /// The points of the tour.
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// The tour as it stands, from some point on (a rotation of it).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The slot of point `p` in [`TwoOpt::order`].
    pub fn slot_of(&self, p: u32) -> usize {
        self.pos[p as usize] as usize
    }

    /// Improving moves applied so far.
    pub fn moves(&self) -> usize {
        self.moves
    }

    /// Whether a move is under way: a long reversal goes on over several
    /// steps (meanwhile the order is a whole tour, half turned). A search
    /// or a refill under way leaves the tour as it is.
    pub fn is_moving(&self) -> bool {
        self.reversal.is_some()
    }

    /// Whether no improving move is left.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Consumes the run and returns the tour (a rotation of it, as [`TwoOpt::order`]).
    pub fn into_order(self) -> Vec<u32> {
        self.order
    }

    fn dist(&self, a: u32, b: u32) -> f64 {
        let straight = self.points[a as usize].distance(self.points[b as usize]);
        match &self.metric {
            Some(metric) => metric.distance(a, b, straight),
            None => straight,
        }
    }

    /// The distance the run measures between points `a` and `b` (flown, when
    /// a metric is set).
    pub fn distance(&self, a: u32, b: u32) -> f64 {
        self.dist(a, b)
    }

    /// The point at tour position `i` (taken modulo the tour's length; the
    /// callers' `i` stay below twice the length).
    fn at(&self, i: usize) -> u32 {
        let (k, n) = (i + self.base, self.order.len());
        debug_assert!(k < 3 * n);
        self.order[if k >= 2 * n { k - 2 * n } else { wrap(k, n) }]
    }

    /// The tour position of point `p`.
    fn position(&self, p: u32) -> usize {
        let n = self.order.len();
        wrap(self.pos[p as usize] as usize + n - self.base, n)
    }

    /// Works through up to `budget` queued points; returns whether the run is done.
    pub fn step(&mut self, budget: usize) -> bool {
        let mut meter = Meter::default();
        meter.start(budget as u64 * UNITS_QUERY);
        self.step_metered(&mut meter)
    }

    /// Works through queued points until the meter's budget is spent
    /// ([`UNITS_QUERY`] units a point plus the buckets and points its 2-opt
    /// radius covers; a full sweep's refill one unit a
    /// point); returns whether the run is done. The run ends the same,
    /// however it is sliced.
    pub fn step_metered(&mut self, meter: &mut Meter) -> bool {
        while !self.done && !meter.spent() {
            if self.reversal.is_some() {
                self.go_on_reversing(meter);
                continue;
            }
            if let Some(copied) = self.refill {
                self.go_on_refilling(copied, meter);
                continue;
            }
            if let Some(mut scan) = self.scan.take() {
                // The search's buckets and points, as far as the budget goes.
                let (work, over) = self.scan_two_opt(&mut scan, meter.left());
                meter.add(work);
                if !over {
                    self.scan = Some(scan);
                    continue;
                }
                if !self.neighbours.is_empty() {
                    meter.add(OR_UNITS);
                }
                if let Some(mv) = self.best_move(scan.a, scan.best) {
                    meter.add(self.apply(mv, scan.a));
                }
                continue;
            }
            let Some(a) = self.queue.pop_front() else {
                if self.focused {
                    self.done = true;
                    break;
                }
                if self.kicks.as_ref().is_some_and(|k| k.active) {
                    self.end_kick();
                    meter.add(KICK_UNITS);
                    continue;
                }
                if self.sweeping && !self.moved_in_sweep {
                    if self.kicks.as_ref().is_some_and(|k| !k.finishing) {
                        self.kick(meter);
                        meter.add(KICK_UNITS);
                        continue;
                    }
                    self.done = true;
                    break;
                }
                self.sweeping = true;
                self.moved_in_sweep = false;
                self.refill = Some(0);
                continue;
            };
            self.queued[a as usize] = false;
            // A point's search costs two queries (its tour neighbours and
            // candidates' positions are scattered over large arrays), plus
            // the buckets and points its 2-opt radius covers (long legs
            // cover many).
            meter.add(2 * UNITS_QUERY);
            self.scan = Some(Scan { a, next: 0, best: None });
        }
        self.done
    }

    /// Runs to the end.
    pub fn run(&mut self) {
        while !self.step(4096) {}
    }

    fn enqueue(&mut self, p: u32) {
        if !self.queued[p as usize] {
            self.queued[p as usize] = true;
            self.queue.push_back(p);
        }
    }

    /// Copies the tour into the queue from position `copied` on (every
    /// point queued, in tour order from the tour's start), until it is
    /// done or the budget is spent (one unit a point).
    fn go_on_refilling(&mut self, mut copied: usize, meter: &mut Meter) {
        let n = self.order.len();
        while copied < n {
            if meter.spent() {
                self.refill = Some(copied);
                return;
            }
            let until = (copied + REFILL_PER_CHECK).min(n);
            for k in copied..until {
                let p = self.at(k);
                self.queue.push_back(p);
                self.queued[p as usize] = true;
            }
            meter.add((until - copied) as u64);
            copied = until;
        }
        self.refill = None;
    }

    /// The best improving move that starts at `a`, given `two_opt`, the
    /// best of its 2-opt candidates.
    fn best_move(&self, a: u32, two_opt: Option<Move>) -> Option<Move> {
        let or_opt = if self.neighbours.is_empty() { None } else { self.best_or_opt(a) };
        match (two_opt, or_opt) {
            (Some(t), Some(o)) => Some(if o.gain() > t.gain() { o } else { t }),
            (t, o) => t.or(o),
        }
    }

    /// The best Or-opt move of a segment that starts at `a` (going forward).
    fn best_or_opt(&self, a: u32) -> Option<Move> {
        let n = self.order.len();
        let i = self.position(a);
        let mut best: Option<Move> = None;
        for len in 1..=OR_MAX_SEGMENT.min(n.saturating_sub(3)) {
            let first = a;
            let last = self.at(i + len - 1);
            let before = self.at(i + n - 1);
            let after_seg = self.at(i + len);
            let removed = self.dist(before, first) + self.dist(last, after_seg) - self.dist(before, after_seg);
            if removed <= MIN_GAIN_M {
                continue;
            }
            let in_segment = |p: u32| wrap(self.position(p) + n - i, n) < len;
            for &end in &[first, last] {
                for &x in self.neighbours[end as usize].iter().take_while(|&&x| x != NO_POINT) {
                    // With kicks on a large tour, the gain criterion: a new
                    // edge from `end` no shorter than the gain at stake ends
                    // the list (nearest first; a flown distance is never
                    // shorter than this). Small tours search every neighbour.
                    if self.kicks.is_some()
                        && n > KICKS_SMALL_UPTO
                        && self.points[end as usize].distance(self.points[x as usize]) >= removed
                    {
                        break;
                    }
                    if in_segment(x) {
                        continue;
                    }
                    // Insert between x and its successor, or its predecessor and x.
                    for (u, v) in [(x, self.at(self.position(x) + 1)), (self.at(self.position(x) + n - 1), x)] {
                        if in_segment(u) || in_segment(v) {
                            continue;
                        }
                        // With kicks, a shift rewrites at most OR_MAX_WRITES
                        // slots (see `shift`): a step stays bounded.
                        let q = (self.position(u) + 2 * n - (i + len)) % n;
                        if self.kicks.is_some() && (q + 1 + len).min(n - q) > OR_MAX_WRITES {
                            continue;
                        }
                        let base = self.dist(u, v);
                        let forward = self.dist(u, first) + self.dist(last, v) - base;
                        let backward = self.dist(u, last) + self.dist(first, v) - base;
                        let (cost, reversed) = if backward < forward { (backward, true) } else { (forward, false) };
                        let gain = removed - cost;
                        if gain > MIN_GAIN_M && best.is_none_or(|m| gain > m.gain()) {
                            best = Some(Move::Shift { gain, start: i, len, after: u, reversed });
                        }
                    }
                }
            }
        }
        best
    }

    /// Goes on with `scan`, the search for the best improving 2-opt move
    /// that has its point as an endpoint, for about `budget` units (its
    /// best so far kept in it); returns the work and whether it is done.
    /// The tour must not change between its parts.
    fn scan_two_opt(&self, scan: &mut Scan, budget: u64) -> (u64, bool) {
        let a = scan.a;
        let n = self.order.len();
        let i = self.position(a);
        let succ = self.at(i + 1);
        let pred = self.at(i + n - 1);
        let radius = self.dist(a, succ).max(self.dist(pred, a));
        let mut best = scan.best;
        let pa = self.points[a as usize];
        let (d_succ, d_pred) = (self.dist(a, succ), self.dist(pred, a));
        let (work, over) = self.buckets.scan_near(pa, radius, &mut scan.next, budget, |c| {
            // A flown distance is never shorter than the straight one: test that first.
            if c == a || pa.distance(self.points[c as usize]) >= radius {
                return;
            }
            let d_ac = self.dist(a, c);
            let j = self.position(c);
            // Successor side: (a, succ), (c, c+1) -> (a, c), (succ, c+1).
            let c_next = self.at(j + 1);
            if c != succ && c_next != a && d_ac < d_succ {
                let gain = d_succ + self.dist(c, c_next) - d_ac - self.dist(succ, c_next);
                if gain > MIN_GAIN_M && best.is_none_or(|m: Move| gain > m.gain()) {
                    best = Some(Move::Reverse { gain, from: (i + 1) % n, to: j });
                }
            }
            // Predecessor side: (pred, a), (c-1, c) -> (c, a), (pred, c-1).
            let c_prev = self.at(j + n - 1);
            if c != pred && c_prev != a && d_ac < d_pred {
                let gain = d_pred + self.dist(c_prev, c) - d_ac - self.dist(pred, c_prev);
                if gain > MIN_GAIN_M && best.is_none_or(|m: Move| gain > m.gain()) {
                    best = Some(Move::Reverse { gain, from: i, to: (j + n - 1) % n });
                }
            }
        });
        scan.best = best;
        (work, over)
    }

    /// Applies `mv`, found from point `a` (queued again after the move's
    /// ends); returns its work units (the points it rewrote). A reversal
    /// only starts here: the next steps make its swaps.
    fn apply(&mut self, mv: Move, a: u32) -> u64 {
        let units = match mv {
            Move::Reverse { from, to, .. } => {
                self.start_reversal(from, to, a);
                0
            }
            Move::Shift { start, len, after, reversed, .. } => {
                let written = self.shift(start, len, after, reversed);
                self.enqueue(a);
                written
            }
        };
        self.moves += 1;
        self.moved_in_sweep = true;
        if let Some(kicks) = &mut self.kicks
            && kicks.active
        {
            kicks.delta -= mv.gain();
        }
        units as u64
    }

    /// Writes point `p` into slot `slot`, journaled while a kick settles.
    fn put(&mut self, slot: usize, p: u32) {
        if let Some(kicks) = &mut self.kicks
            && kicks.active
        {
            kicks.journal.push((slot as u32, self.order[slot]));
        }
        self.order[slot] = p;
        self.pos[p as usize] = slot as u32;
    }

    /// The generator's next number below `bound` (xorshift64*).
    fn draw(kicks: &mut Kicks, bound: u64) -> u64 {
        let mut x = kicks.rng;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        kicks.rng = x;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) % bound
    }

    /// Makes the next kick (or, with none left, starts the last sweep).
    ///
    /// A kick starts just before a site, at a point `a`, and makes one of
    /// these moves, improving or not:
    /// - the stretch of 1 to [`KICK_STRETCH`] points after `a`, turned
    ///   round or not, changes places with the stretch that follows it
    ///   (half the kicks; on tours of at most [`KICK_MAX_WRITES`] points,
    ///   every other one of these takes stretches of any length, a double
    ///   bridge);
    /// - that stretch moves between one of `a`'s nearest points and that
    ///   point's successor, however far along the tour it is;
    /// - a 2-opt move joins `a` to one of its nearest points (a quarter each).
    ///
    /// The last two only when they rewrite at most [`KICK_MAX_WRITES`]
    /// slots (else the first is made).
    fn kick(&mut self, meter: &mut Meter) {
        let n = self.order.len();
        if self.kicks.as_ref().is_some_and(|k| k.collecting.is_some()) {
            self.collect_sites(meter);
            return;
        }
        let Some(kicks) = &mut self.kicks else { return };
        if kicks.left == 0 {
            if kicks.round < self.kick_rounds && (kicks.round == 0 || kicks.kept > kicks.kept_before) {
                kicks.collecting = Some(0);
                kicks.sites.clear();
                return;
            }
            kicks.finishing = true;
            self.sweeping = true;
            self.moved_in_sweep = false;
            self.refill = Some(0);
            return;
        }
        kicks.left -= 1;
        let longest = KICK_STRETCH.min((n as u64 - 2) / 2);
        let count = kicks.sites.len() as u64;
        let pick = Self::draw(kicks, count) as usize;
        let site = kicks.sites[pick];
        let back = Self::draw(kicks, longest.min(8)) as usize;
        let i = wrap(self.position(site) + n - back, n);
        let Some(kicks) = &mut self.kicks else { return };
        let l1 = 1 + Self::draw(kicks, longest) as usize;
        let l2 = 1 + Self::draw(kicks, longest) as usize;
        let reversed = Self::draw(kicks, 2) == 1;
        let kind = Self::draw(kicks, 4);
        let near = Self::draw(kicks, OR_NEIGHBOURS as u64) as usize;
        let (l1, l2) = if kind == 3 && n <= KICK_MAX_WRITES {
            // A double bridge anywhere on a small tour.
            let half = (n as u64 - 2) / 2;
            (1 + Self::draw(kicks, half) as usize, 1 + Self::draw(kicks, half) as usize)
        } else {
            (l1, l2)
        };
        let (a, b1, bl, e) = (self.at(i), self.at(i + 1), self.at(i + l1), self.at(i + l1 + 1));
        let (x, y) = if reversed { (bl, b1) } else { (b1, bl) };
        let c = self.neighbours.get(a as usize).map_or(NO_POINT, |list| list[near]);
        // A 2-opt move to a near point, improving or not: it turns round
        // the stretch between them (when that is short enough).
        if kind == 2 && c != NO_POINT && c != a && c != b1 {
            let j = self.position(c);
            let len = wrap(j + n - i, n);
            if len.min(n - len) <= KICK_MAX_WRITES {
                let cs = self.at(j + 1);
                let delta = self.dist(a, c) + self.dist(b1, cs) - self.dist(a, b1) - self.dist(c, cs);
                self.begin_kick(delta);
                self.start_reversal((i + 1) % n, j, a);
                return;
            }
        }
        // The point the stretch follows afterwards, and the kick's cost.
        let mut target = None;
        if kind == 1 && c != NO_POINT && c != a && wrap(self.position(c) + n - (i + 1), n) >= l1 {
            let q = wrap(self.position(c) + n - (i + 1 + l1), n);
            if (q + 1 + l1).min(n - q) <= KICK_MAX_WRITES {
                let cs = self.at(self.position(c) + 1);
                let out = self.dist(a, e) - self.dist(a, b1) - self.dist(bl, e);
                target = Some((c, out + self.dist(c, x) + self.dist(y, cs) - self.dist(c, cs)));
            }
        }
        let (after, delta) = target.unwrap_or_else(|| {
            let (c1, cl, d) = (e, self.at(i + l1 + l2), self.at(i + l1 + l2 + 1));
            let before = self.dist(a, b1) + self.dist(bl, c1) + self.dist(cl, d);
            (cl, self.dist(a, c1) + self.dist(cl, x) + self.dist(y, d) - before)
        });
        self.begin_kick(delta);
        let written = self.shift((i + 1) % n, l1, after, reversed);
        meter.add(written as u64);
    }

    /// Starts journaling a kick that costs `delta`.
    fn begin_kick(&mut self, delta: f64) {
        if let Some(kicks) = &mut self.kicks {
            kicks.active = true;
            kicks.journal.clear();
            kicks.base = self.base;
            kicks.delta = delta;
        }
    }

    /// Goes on collecting the round's sites; at the end, sets its kicks.
    fn collect_sites(&mut self, meter: &mut Meter) {
        let n = self.order.len();
        let Some(mut kicks) = self.kicks.take() else { return };
        let mut next = kicks.collecting.unwrap_or(0);
        // At least one batch a call: the caller may have spent the budget.
        loop {
            let until = (next + SITES_PER_CHECK).min(n);
            for k in next..until {
                let (p, succ) = (self.at(k), self.at(k + 1));
                let nearest = match self.neighbours.get(p as usize) {
                    Some(list) if list[0] != NO_POINT => self.dist(p, list[0]),
                    _ => 0.0,
                };
                if self.dist(p, succ) > nearest * self.site_slack + MIN_GAIN_M {
                    kicks.sites.push(p);
                }
            }
            meter.add(2 * (until - next) as u64);
            next = until;
            if next == n || meter.spent() {
                break;
            }
        }
        if next < n {
            kicks.collecting = Some(next);
        } else {
            kicks.collecting = None;
            let small = if n <= KICKS_SMALL_UPTO { (KICKS_SMALL * n as u64).min(KICKS_SMALL_MAX) } else { 0 };
            kicks.left =
                if kicks.sites.is_empty() { 0 } else { (self.kicks_per_site * kicks.sites.len() as u64).max(small) };
            kicks.round = if kicks.sites.is_empty() { self.kick_rounds } else { kicks.round + 1 };
            kicks.kept_before = kicks.kept;
        }
        self.kicks = Some(kicks);
    }

    /// Ends a settled kick: kept when the tour is shorter, else undone.
    fn end_kick(&mut self) {
        let Some(mut kicks) = self.kicks.take() else { return };
        kicks.active = false;
        if kicks.delta < -MIN_GAIN_M {
            kicks.kept += 1;
        } else {
            for &(slot, p) in kicks.journal.iter().rev() {
                self.order[slot as usize] = p;
                self.pos[p as usize] = slot;
            }
            self.base = kicks.base;
        }
        kicks.journal.clear();
        self.kicks = Some(kicks);
        // The tour is a local optimum again (as far as the kick reached):
        // the next empty queue makes the next kick, not a sweep.
        self.moved_in_sweep = false;
    }

    /// Moves the segment of `len` points at position `start` to follow
    /// point `after`; returns how many slots it rewrote.
    ///
    /// The tour afterwards starts at the point that followed the segment
    /// and runs to `after`, the segment, then the rest. Only the stretch
    /// between the segment and `after` moves, the shorter way round: the
    /// rest stays in its slots and `base` absorbs the rotation.
    fn shift(&mut self, start: usize, len: usize, after: u32, reversed: bool) -> usize {
        let n = self.order.len();
        let mut segment: Vec<u32> = (0..len).map(|k| self.at(start + k)).collect();
        let ends = [self.at(start + n - 1), segment[0], segment[len - 1], self.at(start + len), after];
        if reversed {
            segment.reverse();
        }
        // The points after the segment, from the one that follows it: `after` is the q-th.
        let rest = |k: usize| self.at(start + len + k);
        let q = (self.position(after) + n - (start + len)) % n;
        let (first_slot, base, written): (usize, usize, Vec<u32>) = if q + 1 + len < n - q {
            // Keep the slots from after's successor on; the points up to
            // `after` move back into the segment's slots.
            let written = (0..=q).map(rest).chain(segment).collect();
            let base = (start + self.base) % n;
            (base, base, written)
        } else {
            // Keep the slots up to `after`; the segment and the points from
            // after's successor move forward.
            let written = segment.into_iter().chain((q + 1..n - len).map(rest)).collect();
            let base = (start + len + self.base) % n;
            ((base + q + 1) % n, base, written)
        };
        for (k, &p) in written.iter().enumerate() {
            self.put((first_slot + k) % n, p);
        }
        self.base = base;
        let after_next = self.at(self.position(after) + len + 1);
        for p in ends.into_iter().chain([after_next]) {
            self.enqueue(p);
        }
        written.len()
    }

    /// Starts reversing the tour between two positions (or the rest of
    /// the cycle, whichever is shorter); point `then` is queued after the
    /// move's ends once it is done.
    fn start_reversal(&mut self, from: usize, to: usize, then: u32) {
        let n = self.order.len();
        let len = (to + n - from) % n + 1;
        // Reversing a segment or its complement gives the same cycle.
        let (from, to, len) = if 2 * len > n { ((to + 1) % n, (from + n - 1) % n, n - len) } else { (from, to, len) };
        let ends = [self.at(from + n - 1), self.at(from), self.at(to), self.at(to + 1)];
        self.reversal = Some(Reversal { from, to, len, next: 0, ends, then });
    }

    /// Makes the reversal's swaps until it is done or the meter's budget is
    /// spent (two units a swap). Between steps the order is still a whole
    /// tour, half turned; no move is searched until the reversal is done.
    fn go_on_reversing(&mut self, meter: &mut Meter) {
        let Some(mut r) = self.reversal.take() else { return };
        let n = self.order.len();
        while r.next < r.len / 2 {
            if meter.spent() {
                self.reversal = Some(r);
                return;
            }
            let until = (r.next + SWAPS_PER_CHECK).min(r.len / 2);
            for k in r.next..until {
                let x = (r.from + k + self.base) % n;
                let y = (r.to + n - k + self.base) % n;
                let (px, py) = (self.order[x], self.order[y]);
                self.put(x, py);
                self.put(y, px);
            }
            meter.add(2 * (until - r.next) as u64);
            r.next = until;
        }
        for p in r.ends {
            self.enqueue(p);
        }
        self.enqueue(r.then);
    }
}

/// `k` modulo `n`, for `k < 2n` (a subtraction instead of a division, in
/// the search's innermost loops).
fn wrap(k: usize, n: usize) -> usize {
    debug_assert!(k < 2 * n);
    if k >= n { k - n } else { k }
}

/// Length of the closed tour visiting `points` in `order`.
pub fn closed_length(points: &[DVec2], order: &[u32]) -> f64 {
    if order.len() < 2 {
        return 0.0;
    }
    let mut total = 0.0;
    for w in 0..order.len() {
        let a = points[order[w] as usize];
        let b = points[order[(w + 1) % order.len()] as usize];
        total += a.distance(b);
    }
    total
}

/// The largest gain of any 2-opt move on the tour (0 if none improves), by brute force.
///
/// O(n²); for tests and verification.
pub fn best_exhaustive_gain(points: &[DVec2], order: &[u32]) -> f64 {
    let n = order.len();
    let mut best = 0.0_f64;
    if n < 4 {
        return best;
    }
    let p = |i: usize| points[order[i % n] as usize];
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let gain =
                p(i).distance(p(i + 1)) + p(j).distance(p(j + 1)) - p(i).distance(p(j)) - p(i + 1).distance(p(j + 1));
            best = best.max(gain);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests

    use glam::DVec2;
    use proptest::prelude::*;

    use super::{SWAPS_PER_CHECK, TwoOpt, closed_length};
    use crate::step::Meter;

    /// A reversal of thousands of points goes on over many small steps,
    /// each a bounded number of swaps, and ends on the tour an unsliced run
    /// finds.
    #[test]
    fn a_long_reversal_is_spread_over_steps() {
        let n = 20_000u32;
        let points: Vec<DVec2> =
            (0..n).map(|k| DVec2::from_angle(f64::from(k) / f64::from(n) * std::f64::consts::TAU) * 1000.0).collect();
        // The circle with a quarter of it turned round: two crossings, which
        // one reversal of 5,000 points undoes.
        let mut order: Vec<u32> = (0..n).collect();
        order[5_000..10_000].reverse();
        let mut whole = TwoOpt::new(points.clone(), order.clone(), 10.0);
        whole.run();
        let mut sliced = TwoOpt::new(points, order, 10.0);
        let (mut steps, mut moving) = (0, 0);
        while !sliced.step(4) {
            steps += 1;
            moving += usize::from(sliced.is_moving());
        }
        // 2,500 swaps, one batch between looks at the meter (a step of 256
        // units makes one batch): every batch but the last ends a step.
        assert!(moving >= 2_500 / SWAPS_PER_CHECK, "{moving} of {steps} steps ended mid-reversal");
        assert_eq!(sliced.order(), whole.order());
        assert!(!sliced.is_moving());
    }

    /// A focused search repairs a local change from the points around it
    /// and ends when they settle, without the sweeps of a full search: a
    /// 2-opt optimum with one stretch turned round is 2-opt optimal again,
    /// as short as before, after a few points' searches.
    #[test]
    fn a_focused_search_repairs_a_local_change_without_sweeping() {
        let n = 4_000u32;
        let points: Vec<DVec2> =
            (0..n).map(|k| DVec2::from_angle(f64::from(k) / f64::from(n) * std::f64::consts::TAU) * 1000.0).collect();
        let optimal: Vec<u32> = (0..n).collect();
        let mut changed = optimal.clone();
        changed[1_000..1_010].reverse();
        let bucket = 10.0;
        let grid = crate::spatial::BucketGrid::new(&points, bucket);
        let mut pos = vec![0; n as usize];
        for (k, &p) in changed.iter().enumerate() {
            pos[p as usize] = k as u32;
        }
        let mut run =
            TwoOpt::with_positions(points.clone(), changed.clone(), pos, grid).focused_on(&[999, 1_000, 1_009, 1_010]);
        let mut meter = Meter { done: 0, until: u64::MAX };
        assert!(run.step_metered(&mut meter));
        let before = closed_length(&points, &optimal);
        assert!(
            (closed_length(&points, run.order()) - before).abs() < 1e-6,
            "the repair is not as short as the optimum"
        );
        assert!(run.moves() >= 1);
        // A full search from the same tour reads every point at least twice.
        let mut full = TwoOpt::new(points.clone(), changed, bucket);
        let mut full_meter = Meter { done: 0, until: u64::MAX };
        assert!(full.step_metered(&mut full_meter));
        assert!(meter.done * 50 < full_meter.done, "focused {} units, full {}", meter.done, full_meter.done);
    }

    /// A scrambled order of `n` points (deterministic per seed).
    fn scrambled(n: usize, seed: u64) -> Vec<u32> {
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        for i in (1..n).rev() {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            order.swap(i, (state >> 33) as usize % (i + 1));
        }
        order
    }

    /// Points of a hexagonal lattice (spacing 10) in a rough disc, and a
    /// sink outside it: a tour's shape like the planner's.
    fn lattice(count: usize) -> Vec<DVec2> {
        let mut points = vec![DVec2::new(-40.0, -35.0)];
        let side = (count as f64).sqrt().ceil() as i32 + 2;
        'rows: for row in 0..side {
            for col in 0..side {
                let p = DVec2::new(f64::from(col) * 10.0 + if row % 2 == 1 { 5.0 } else { 0.0 }, f64::from(row) * 8.66);
                if points.len() > count {
                    break 'rows;
                }
                points.push(p);
            }
        }
        points
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Iterated local search: every step leaves a whole tour with
        /// consistent positions (kicks undone from their journal included);
        /// the result is no longer than the plain local optimum from the
        /// same start, is still a 2-opt local optimum, and is the same
        /// however the run is sliced.
        #[test]
        fn kicks_keep_the_tour_whole_and_never_lose(
            raw in prop::collection::vec((0.0f64..100.0, 0.0f64..100.0), 8..60),
            seed in 0u64..1000,
            on_lattice in any::<bool>(),
        ) {
            let points: Vec<DVec2> = if on_lattice {
                lattice(raw.len())
            } else {
                raw.iter().map(|&(x, y)| DVec2::new(x, y)).collect()
            };
            let n = points.len();
            let order = scrambled(n, seed);
            let mut plain = TwoOpt::with_or_opt(points.clone(), order.clone(), 10.0);
            plain.run();
            let mut whole = TwoOpt::with_or_opt(points.clone(), order.clone(), 10.0).with_kicks(seed);
            whole.run();
            let mut sliced = TwoOpt::with_or_opt(points.clone(), order, 10.0).with_kicks(seed);
            let mut steps = 0;
            while !sliced.step(1) {
                steps += 1;
                prop_assert!(steps < 2_000_000, "no end after {} steps", steps);
                let mut seen = vec![false; n];
                for (slot, &p) in sliced.order().iter().enumerate() {
                    prop_assert!(!seen[p as usize], "point {} twice", p);
                    seen[p as usize] = true;
                    prop_assert_eq!(sliced.pos[p as usize] as usize, slot);
                }
            }
            prop_assert_eq!(sliced.order(), whole.order());
            let (best, local) = (closed_length(&points, whole.order()), closed_length(&points, plain.order()));
            prop_assert!(best <= local + 1e-9, "kicks made {} from {}", best, local);
            prop_assert!(super::best_exhaustive_gain(&points, whole.order()) < 1e-7);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Moves applied one queued point at a time (2-opt reversals and
        /// Or-opt shifts, both of which rotate the tour through `base`) keep
        /// the tour a permutation with consistent positions, and every
        /// applied move shortens it: a move applied other than evaluated
        /// would show as a longer tour or a broken position.
        #[test]
        fn every_move_keeps_the_tour_whole_and_shortens_it(
            raw in prop::collection::vec((0.0f64..100.0, 0.0f64..100.0), 6..80),
            seed in 0u64..1000,
        ) {
            let points: Vec<DVec2> = raw.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
            let n = points.len();
            let mut order: Vec<u32> = (0..n as u32).collect();
            // A scrambled start (deterministic per seed).
            let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            for i in (1..n).rev() {
                state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                order.swap(i, (state >> 33) as usize % (i + 1));
            }
            let mut run = TwoOpt::with_or_opt(points.clone(), order, 10.0);
            let mut length = closed_length(&points, run.order());
            let mut moves = run.moves();
            for _ in 0..200_000 {
                let done = run.step(1);
                let mut seen = vec![false; n];
                for (slot, &p) in run.order().iter().enumerate() {
                    prop_assert!(!seen[p as usize], "point {} twice", p);
                    seen[p as usize] = true;
                    prop_assert_eq!(run.pos[p as usize] as usize, slot);
                }
                if run.is_moving() {
                    // A reversal half made: a whole tour, shorter once it is done.
                    continue;
                }
                let now = closed_length(&points, run.order());
                if run.moves() > moves {
                    prop_assert!(now < length - 1e-9, "a move made the tour {} from {}", now, length);
                } else {
                    prop_assert!((now - length).abs() < 1e-9);
                }
                length = now;
                moves = run.moves();
                if done {
                    return Ok(());
                }
            }
            prop_assert!(false, "no local optimum after 200,000 steps");
        }
    }
}
