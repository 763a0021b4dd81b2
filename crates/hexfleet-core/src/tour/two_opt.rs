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
//! Segment reversals take the shorter side of the cycle. Typical cost on
//! lattice tours is close to linear in the number of points.

use std::collections::VecDeque;

use glam::DVec2;

use crate::spatial::BucketGrid;

/// Gains below this many metres are treated as no gain (rounding noise).
pub const MIN_GAIN_M: f64 = 1e-7;

/// An improving move: reverse the tour between two positions (inclusive).
#[derive(Debug, Clone, Copy)]
struct Move {
    gain: f64,
    from: usize,
    to: usize,
}

/// A 2-opt run over a closed tour of points.
#[derive(Debug, Clone)]
pub struct TwoOpt {
    points: Vec<DVec2>,
    order: Vec<u32>,
    pos: Vec<u32>,
    buckets: BucketGrid,
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    sweeping: bool,
    moved_in_sweep: bool,
    moves: usize,
    done: bool,
}

impl TwoOpt {
    /// Starts from the closed tour `order` (a permutation of `0..points.len()`).
    pub fn new(points: Vec<DVec2>, order: Vec<u32>, bucket_m: f64) -> TwoOpt {
        let n = points.len();
        let mut pos = vec![0; n];
        for (i, &p) in order.iter().enumerate() {
            pos[p as usize] = i as u32;
        }
        let buckets = BucketGrid::new(&points, bucket_m);
        let queue: VecDeque<u32> = order.iter().copied().collect();
        TwoOpt {
            points,
            order,
            pos,
            buckets,
            queue,
            queued: vec![true; n],
            sweeping: false,
            moved_in_sweep: false,
            moves: 0,
            done: n < 4,
        }
    }

    /// The tour as it stands.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Improving moves applied so far.
    pub fn moves(&self) -> usize {
        self.moves
    }

    /// Whether no improving move is left.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Consumes the run and returns the tour.
    pub fn into_order(self) -> Vec<u32> {
        self.order
    }

    fn dist(&self, a: u32, b: u32) -> f64 {
        self.points[a as usize].distance(self.points[b as usize])
    }

    fn at(&self, i: usize) -> u32 {
        self.order[i % self.order.len()]
    }

    /// Works through up to `budget` queued points; returns whether the run is done.
    pub fn step(&mut self, budget: usize) -> bool {
        for _ in 0..budget {
            if self.done {
                break;
            }
            let Some(a) = self.queue.pop_front() else {
                if self.sweeping && !self.moved_in_sweep {
                    self.done = true;
                    break;
                }
                self.sweeping = true;
                self.moved_in_sweep = false;
                self.queue.extend(self.order.iter().copied());
                self.queued.fill(true);
                continue;
            };
            self.queued[a as usize] = false;
            if let Some(mv) = self.best_move(a) {
                self.apply(mv);
                self.enqueue(a);
            }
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

    /// The best improving move that has `a` as an endpoint.
    fn best_move(&self, a: u32) -> Option<Move> {
        let n = self.order.len();
        let i = self.pos[a as usize] as usize;
        let succ = self.at(i + 1);
        let pred = self.at(i + n - 1);
        let radius = self.dist(a, succ).max(self.dist(pred, a));
        let mut best: Option<Move> = None;
        let pa = self.points[a as usize];
        self.buckets.for_each_near(pa, radius, |c| {
            if c == a {
                return;
            }
            let d_ac = self.dist(a, c);
            let j = self.pos[c as usize] as usize;
            // Successor side: (a, succ), (c, c+1) -> (a, c), (succ, c+1).
            let c_next = self.at(j + 1);
            if c != succ && c_next != a && d_ac < self.dist(a, succ) {
                let gain = self.dist(a, succ) + self.dist(c, c_next) - d_ac - self.dist(succ, c_next);
                if gain > MIN_GAIN_M && best.is_none_or(|m| gain > m.gain) {
                    best = Some(Move { gain, from: (i + 1) % n, to: j });
                }
            }
            // Predecessor side: (pred, a), (c-1, c) -> (c, a), (pred, c-1).
            let c_prev = self.at(j + n - 1);
            if c != pred && c_prev != a && d_ac < self.dist(pred, a) {
                let gain = self.dist(pred, a) + self.dist(c_prev, c) - d_ac - self.dist(pred, c_prev);
                if gain > MIN_GAIN_M && best.is_none_or(|m| gain > m.gain) {
                    best = Some(Move { gain, from: i, to: (j + n - 1) % n });
                }
            }
        });
        best
    }

    fn apply(&mut self, mv: Move) {
        let n = self.order.len();
        let (from, to) = (mv.from, mv.to);
        let len = (to + n - from) % n + 1;
        // Reversing a segment or its complement gives the same cycle.
        let (from, to, len) = if 2 * len > n { ((to + 1) % n, (from + n - 1) % n, n - len) } else { (from, to, len) };
        let ends = [self.at(from + n - 1), self.at(from), self.at(to), self.at(to + 1)];
        for k in 0..len / 2 {
            let x = (from + k) % n;
            let y = (to + n - k) % n;
            self.order.swap(x, y);
            self.pos[self.order[x] as usize] = x as u32;
            self.pos[self.order[y] as usize] = y as u32;
        }
        self.moves += 1;
        self.moved_in_sweep = true;
        for p in ends {
            self.enqueue(p);
        }
    }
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
