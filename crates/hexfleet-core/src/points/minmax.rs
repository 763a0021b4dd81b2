//! The min-max multiple-TSP over points: `m` closed tours from their
//! depots that visit every point once, the longest mission time as small
//! as it can be (the sum of them second).
//!
//! **Method: ruin and recreate under simulated annealing.** Each iteration
//! removes strings of consecutive points near a seed point (the seed from
//! the longest tour half of the time), puts every removed point back at
//! the place where it lengthens the fleet's longest tour least (then its
//! own tour least; a place is skipped now and then, so the search does
//! not run in circles), and 2-opts the tours it touched. The result is
//! kept by the annealing rule on the score `max + λ·mean` (the longest
//! tour, and a little of the others so that a move which shortens one
//! without changing the longest is not lost), the temperature falling
//! geometrically over the iterations. The best plan seen, by (longest,
//! sum), is the answer.
//!
//! For large inputs the candidate places of a point are those next to its
//! nearest neighbours (and every tour's depot legs), and 2-opt looks at
//! the moves around the points moved only; small inputs scan every place.
//!
//! Everything is driven by a seeded generator and counts iterations (never
//! a clock): the same inputs give the same tours.

use glam::DVec2;

/// Neighbours kept per point for the removal and the candidate places.
const NEIGHBOURS: usize = 24;
/// Largest string removed from one tour.
const MAX_STRING: usize = 10;
/// Average number of points removed per iteration.
const AVERAGE_REMOVED: f64 = 10.0;
/// Inputs up to this many points scan every place when inserting.
const FULL_SCAN_POINTS: usize = 400;
/// Tours up to this long get a full 2-opt after a change.
const FULL_TWO_OPT: usize = 160;
/// Probability that a candidate place is skipped.
const BLINK: f64 = 0.01;

/// One tour to fill: its depot and its UAV's time per metre and per point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Index of its depot in the positions (past the points).
    pub depot: u32,
    /// Seconds per metre (one over the speed).
    pub per_m: f64,
    /// Seconds hovered at each point.
    pub hover_s: f64,
}

/// A min-max mTSP instance: `positions[..points]` are the points to visit,
/// the rest the depots.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Points, then depots (metres).
    pub positions: Vec<DVec2>,
    /// How many of `positions` are points.
    pub points: usize,
    /// The tours to fill.
    pub vehicles: Vec<Vehicle>,
    /// Each point's own hover, seconds, replacing the vehicle's (NaN:
    /// the vehicle's), or empty where no point has one.
    pub own_hover_s: Vec<f64>,
    /// The distances between all positions, row by row, where they are
    /// not straight (legs around no-fly zones); `None`: Euclidean.
    pub matrix: Option<Vec<f64>>,
}

impl Problem {
    /// The distance between positions `a` and `b`.
    fn distance(&self, a: u32, b: u32) -> f64 {
        match &self.matrix {
            Some(m) => m[a as usize * self.positions.len() + b as usize],
            None => self.positions[a as usize].distance(self.positions[b as usize]),
        }
    }

    /// The hover of vehicle `v` at point `p`.
    fn hover(&self, v: &Vehicle, p: u32) -> f64 {
        self.own_hover_s.get(p as usize).copied().filter(|h| !h.is_nan()).unwrap_or(v.hover_s)
    }
}

/// The generator (xorshift64*), seeded.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, bound: usize) -> usize {
        if bound <= 1 {
            return 0;
        }
        (self.next() % bound as u64) as usize
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A state: every tour's points, its length and its time.
#[derive(Debug, Clone, PartialEq)]
struct State {
    tours: Vec<Vec<u32>>,
    length_m: Vec<f64>,
    time_s: Vec<f64>,
}

impl State {
    fn longest(&self) -> f64 {
        self.time_s.iter().copied().fold(0.0, f64::max)
    }

    fn total(&self) -> f64 {
        self.time_s.iter().sum()
    }
}

/// The search, run a number of iterations at a time.
#[derive(Debug, Clone)]
pub struct MinMax {
    problem: Problem,
    neighbours: Vec<Vec<u32>>,
    /// Tour and index of each point in the current state.
    at: Vec<(u32, u32)>,
    current: State,
    best: State,
    /// The tours an iteration changed, as they were before it (tour, points, length, time).
    backup: Vec<(usize, Vec<u32>, f64, f64)>,
    rng: Rng,
    iteration: u64,
    iterations: u64,
    lambda: f64,
    t_start: f64,
    t_end: f64,
}

impl MinMax {
    /// Prepares a search of `iterations` iterations from the sweep's tours.
    pub fn new(problem: Problem, iterations: u64, seed: u64) -> MinMax {
        let neighbours = nearest_neighbours(&problem.positions[..problem.points], NEIGHBOURS);
        let tours = sweep(&problem);
        let mut search = MinMax {
            at: vec![(0, 0); problem.points],
            current: State { tours: Vec::new(), length_m: Vec::new(), time_s: Vec::new() },
            best: State { tours: Vec::new(), length_m: Vec::new(), time_s: Vec::new() },
            backup: Vec::new(),
            neighbours,
            rng: Rng(seed | 1),
            iteration: 0,
            iterations,
            lambda: 0.0,
            t_start: 0.0,
            t_end: 0.0,
            problem,
        };
        let m = search.problem.vehicles.len();
        search.current = State { tours, length_m: vec![0.0; m], time_s: vec![0.0; m] };
        for r in 0..m {
            if search.current.tours[r].len() <= FULL_TWO_OPT {
                search.two_opt_full(r);
            } else {
                search.optimise_long(r);
            }
            search.refresh(r);
        }
        search.reindex_all();
        search.best = search.current.clone();
        let longest = search.current.longest();
        search.lambda = 0.2 / m.max(1) as f64;
        // A typical point's share of a tour, scaled: the temperature starts
        // at a few per cent of one point's detour and ends a hundred times lower.
        let share = longest / (search.problem.points.max(1) as f64 / m.max(1) as f64 + 1.0);
        search.t_start = 0.3 * share;
        search.t_end = search.t_start / 100.0;
        search
    }

    /// Whether every iteration has run.
    pub fn is_done(&self) -> bool {
        self.iteration >= self.iterations
    }

    /// Iterations run so far, and in all.
    pub fn progress(&self) -> (u64, u64) {
        (self.iteration, self.iterations)
    }

    /// The best tours found so far: each vehicle's points in flying order.
    pub fn best_tours(&self) -> &[Vec<u32>] {
        &self.best.tours
    }

    /// The longest time of the best tours, seconds.
    pub fn best_longest_s(&self) -> f64 {
        self.best.longest()
    }

    /// Runs up to `count` iterations; returns whether the search is over.
    pub fn run(&mut self, count: u64) -> bool {
        let end = (self.iteration + count).min(self.iterations);
        while self.iteration < end {
            self.iterate();
            self.iteration += 1;
        }
        self.is_done()
    }

    fn score(&self, state: &State) -> f64 {
        state.longest() + self.lambda * state.total()
    }

    fn temperature(&self) -> f64 {
        let f = self.iteration as f64 / self.iterations.max(1) as f64;
        self.t_start * (self.t_end / self.t_start).powf(f)
    }

    fn distance(&self, a: u32, b: u32) -> f64 {
        self.problem.distance(a, b)
    }

    /// The position index of the `k`-th stop of tour `r` (its depot before
    /// the first point and after the last).
    fn stop(&self, r: usize, k: isize) -> u32 {
        let tour = &self.current.tours[r];
        if k < 0 || k as usize >= tour.len() { self.problem.vehicles[r].depot } else { tour[k as usize] }
    }

    fn refresh(&mut self, r: usize) {
        let tour = &self.current.tours[r];
        let v = self.problem.vehicles[r];
        let mut length = 0.0;
        let mut prev = v.depot;
        let mut hovered = 0.0;
        for &p in tour {
            length += self.distance(prev, p);
            hovered += self.problem.hover(&v, p);
            prev = p;
        }
        if !tour.is_empty() {
            length += self.distance(prev, v.depot);
        }
        self.current.length_m[r] = length;
        self.current.time_s[r] = length * v.per_m + hovered;
    }

    fn reindex(&mut self, r: usize) {
        self.reindex_from(r, 0);
    }

    /// Records the tour and index of tour `r`'s points from index `from` on.
    fn reindex_from(&mut self, r: usize, from: usize) {
        for (k, &p) in self.current.tours[r].iter().enumerate().skip(from) {
            self.at[p as usize] = (r as u32, k as u32);
        }
    }

    fn reindex_all(&mut self) {
        for r in 0..self.current.tours.len() {
            self.reindex(r);
        }
    }

    /// Keeps tour `r` as it is before this iteration first changes it.
    fn touch(&mut self, r: usize, touched: &mut [bool]) {
        if !touched[r] {
            touched[r] = true;
            let c = &self.current;
            self.backup.push((r, c.tours[r].clone(), c.length_m[r], c.time_s[r]));
        }
    }

    fn iterate(&mut self) {
        let old = self.score(&self.current);
        self.backup.clear();
        let mut touched = vec![false; self.current.tours.len()];
        let removed = self.ruin(&mut touched);
        self.recreate(&removed, &mut touched);
        for (r, &t) in touched.iter().enumerate() {
            if t {
                if self.current.tours[r].len() <= FULL_TWO_OPT {
                    self.two_opt_full(r);
                } else {
                    self.two_opt_around(r, &removed);
                }
                self.refresh(r);
                self.reindex(r);
            }
        }
        let new = self.score(&self.current);
        let threshold = old - self.temperature() * self.rng.unit().max(1e-300).ln();
        if new < threshold {
            let (bl, bt) = (self.best.longest(), self.best.total());
            let (cl, ct) = (self.current.longest(), self.current.total());
            if cl < bl - 1e-9 * bl.max(1.0) || (cl <= bl + 1e-9 * bl.max(1.0) && ct < bt - 1e-9 * bt.max(1.0)) {
                self.best = self.current.clone();
            }
        } else {
            for (r, tour, length, time) in std::mem::take(&mut self.backup) {
                self.current.tours[r] = tour;
                self.current.length_m[r] = length;
                self.current.time_s[r] = time;
                self.reindex(r);
            }
        }
    }

    /// Removes strings near a seed point; returns the points removed.
    fn ruin(&mut self, touched: &mut [bool]) -> Vec<u32> {
        let n = self.problem.points;
        let seed = if self.rng.below(2) == 0 {
            let longest = (0..self.current.tours.len())
                .filter(|&r| !self.current.tours[r].is_empty())
                .max_by(|&a, &b| self.current.time_s[a].total_cmp(&self.current.time_s[b]).then(b.cmp(&a)));
            match longest {
                Some(r) => {
                    let tour = &self.current.tours[r];
                    tour[self.rng.below(tour.len())]
                }
                None => self.rng.below(n) as u32,
            }
        } else {
            self.rng.below(n) as u32
        };
        let average = AVERAGE_REMOVED.min(n as f64 / 4.0).max(1.0);
        let max_string = MAX_STRING.min(n.div_ceil(self.current.tours.len().max(1))).max(1);
        let strings = ((4.0 * average / (1.0 + max_string as f64)).floor() as usize).max(1);
        let wanted = self.rng.below(strings) + 1;
        let mut removed: Vec<u32> = Vec::new();
        let mut done_tours: Vec<u32> = Vec::new();
        let candidates: Vec<u32> =
            std::iter::once(seed).chain(self.neighbours[seed as usize].iter().copied()).collect();
        for p in candidates {
            if done_tours.len() >= wanted {
                break;
            }
            let (r, _) = self.at[p as usize];
            if done_tours.contains(&r) || removed.contains(&p) {
                continue;
            }
            let tour_len = self.current.tours[r as usize].len();
            if tour_len == 0 {
                continue;
            }
            let length = self.rng.below(max_string.min(tour_len)) + 1;
            let k = self.at[p as usize].1 as usize;
            // A string of `length` stops holding position k.
            let lo = k.saturating_sub(self.rng.below(length)).min(tour_len - length);
            self.touch(r as usize, touched);
            let tour = &mut self.current.tours[r as usize];
            removed.extend(tour.drain(lo..lo + length));
            done_tours.push(r);
            self.reindex_from(r as usize, lo);
        }
        for &r in &done_tours {
            self.refresh(r as usize);
        }
        removed
    }

    /// Puts the removed points back, one by one, in one of four orders.
    fn recreate(&mut self, removed: &[u32], touched: &mut [bool]) {
        let mut order = removed.to_vec();
        match self.rng.below(11) {
            0..=3 => {
                for i in (1..order.len()).rev() {
                    let j = self.rng.below(i + 1);
                    order.swap(i, j);
                }
            }
            4..=7 => {
                let far = |p: u32| self.nearest_depot_m(p);
                order.sort_by(|&a, &b| far(b).total_cmp(&far(a)).then(a.cmp(&b)));
            }
            8..=9 => {
                let far = |p: u32| self.nearest_depot_m(p);
                order.sort_by(|&a, &b| far(a).total_cmp(&far(b)).then(a.cmp(&b)));
            }
            _ => {
                let centre = order.iter().map(|&p| self.problem.positions[p as usize]).sum::<DVec2>()
                    / order.len().max(1) as f64;
                let d = |p: u32| self.problem.positions[p as usize].distance_squared(centre);
                order.sort_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)));
            }
        }
        for p in order {
            let (r, k) = self.best_place(p);
            self.touch(r, touched);
            self.current.tours[r].insert(k, p);
            self.refresh(r);
            self.reindex_from(r, k);
        }
    }

    fn nearest_depot_m(&self, p: u32) -> f64 {
        self.problem.vehicles.iter().map(|v| self.distance(p, v.depot)).fold(f64::INFINITY, f64::min)
    }

    /// The best place for `p`: (tour, index to insert at).
    fn best_place(&mut self, p: u32) -> (usize, usize) {
        let m = self.current.tours.len();
        // The longest time and the second longest: a tour's insertion is
        // weighed against the longest of the others.
        let (mut first, mut second, mut first_r) = (0.0_f64, 0.0_f64, usize::MAX);
        for r in 0..m {
            let t = self.current.time_s[r];
            if t > first {
                second = first;
                first = t;
                first_r = r;
            } else if t > second {
                second = t;
            }
        }
        let mut best: Option<((f64, f64), usize, usize)> = None;
        let mut consider = |search: &mut MinMax, r: usize, k: usize| {
            if search.rng.unit() < BLINK {
                return;
            }
            let a = search.stop(r, k as isize - 1);
            let b = search.stop(r, k as isize);
            let v = search.problem.vehicles[r];
            let delta = (search.distance(a, p) + search.distance(p, b) - search.distance(a, b)) * v.per_m
                + search.problem.hover(&v, p);
            let others = if r == first_r { second } else { first };
            let key = ((search.current.time_s[r] + delta).max(others), delta);
            if best.is_none_or(|(b, _, _)| key < b) {
                best = Some((key, r, k));
            }
        };
        if self.problem.points <= FULL_SCAN_POINTS {
            for r in 0..m {
                for k in 0..=self.current.tours[r].len() {
                    consider(self, r, k);
                }
            }
        } else {
            for r in 0..m {
                consider(self, r, 0);
                let len = self.current.tours[r].len();
                if len > 0 {
                    consider(self, r, len);
                }
            }
            for i in 0..self.neighbours[p as usize].len() {
                let q = self.neighbours[p as usize][i];
                let (r, k) = self.at[q as usize];
                let (r, k) = (r as usize, k as usize);
                if self.current.tours[r].get(k) != Some(&q) {
                    continue;
                }
                consider(self, r, k);
                consider(self, r, k + 1);
            }
        }
        match best {
            Some((_, r, k)) => (r, k),
            None => (0, 0),
        }
    }

    /// A long tour optimised by the tour module's 2-opt with Or-opt
    /// (neighbour lists), from its sweep order.
    fn optimise_long(&mut self, r: usize) {
        let depot = self.problem.vehicles[r].depot;
        let tour = &self.current.tours[r];
        let mut points: Vec<DVec2> = Vec::with_capacity(tour.len() + 1);
        points.push(self.problem.positions[depot as usize]);
        points.extend(tour.iter().map(|&p| self.problem.positions[p as usize]));
        let (lo, hi) = points.iter().fold((points[0], points[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let extent = hi - lo;
        let bucket = (extent.x.max(1e-3) * extent.y.max(1e-3) / points.len() as f64).sqrt().max(1e-3);
        let order: Vec<u32> = (0..points.len() as u32).collect();
        let mut run = crate::tour::two_opt::TwoOpt::with_or_opt(points, order, bucket);
        run.run();
        let mut order = run.into_order();
        if let Some(k) = order.iter().position(|&i| i == 0) {
            order.rotate_left(k);
        }
        let old = tour.clone();
        self.current.tours[r] = order[1..].iter().map(|&i| old[i as usize - 1]).collect();
    }

    /// 2-opt over every pair of legs of tour `r` (depot legs included), first improvement.
    fn two_opt_full(&mut self, r: usize) {
        let depot = self.problem.vehicles[r].depot;
        let problem = &self.problem;
        let tour = &mut self.current.tours[r];
        let n = tour.len();
        if n < 3 {
            return;
        }
        let at = |tour: &[u32], k: usize| if k == 0 || k > tour.len() { depot } else { tour[k - 1] };
        let d = |a: u32, b: u32| problem.distance(a, b);
        // Stops 0..=n+1 with 0 and n+1 the depot; reversing stops i+1..=j.
        let mut improved = true;
        let mut passes = 0;
        while improved && passes < 50 {
            improved = false;
            passes += 1;
            for i in 0..n {
                let (a, b) = (at(tour, i), at(tour, i + 1));
                let dab = d(a, b);
                for j in i + 2..=n {
                    let (c, e) = (at(tour, j), at(tour, j + 1));
                    let gain = dab + d(c, e) - d(a, c) - d(b, e);
                    if gain > 1e-10 * (dab + 1.0) {
                        tour[i..j].reverse();
                        improved = true;
                        break;
                    }
                }
                if improved {
                    break;
                }
            }
        }
    }

    /// 2-opt moves of tour `r` between the legs at the points `moved` and
    /// those at their neighbours in the same tour.
    fn two_opt_around(&mut self, r: usize, moved: &[u32]) {
        self.reindex(r);
        let depot = self.problem.vehicles[r].depot;
        for &p in moved {
            if self.at[p as usize].0 as usize != r {
                continue;
            }
            for i in 0..self.neighbours[p as usize].len() {
                let q = self.neighbours[p as usize][i];
                let (rq, kq) = self.at[q as usize];
                let kp = self.at[p as usize].1 as usize;
                if rq as usize != r {
                    continue;
                }
                let kq = kq as usize;
                // Legs (p, next p) and (q, next q): make p–q and next p–next q.
                let (i0, j0) = if kp < kq { (kp, kq) } else { (kq, kp) };
                let tour = &self.current.tours[r];
                let at = |k: usize| if k >= tour.len() { depot } else { tour[k] };
                let (a, b, c, e) = (at(i0), at(i0 + 1), at(j0), at(j0 + 1));
                if j0 == i0 + 1 {
                    continue;
                }
                let gain = self.distance(a, b) + self.distance(c, e) - self.distance(a, c) - self.distance(b, e);
                if gain > 1e-10 * (self.distance(a, b) + 1.0) {
                    self.current.tours[r][i0 + 1..=j0].reverse();
                    self.reindex(r);
                }
            }
        }
    }
}

/// The `k` nearest other points of every point (ties: lower index), by a
/// grid of square buckets holding two points each on average (long and
/// thin sets, a line of poles, get one row of them), searched ring by ring.
fn nearest_neighbours(points: &[DVec2], k: usize) -> Vec<Vec<u32>> {
    let n = points.len();
    let k = k.min(n.saturating_sub(1));
    if k == 0 {
        return vec![Vec::new(); n];
    }
    let (lo, hi) = points
        .iter()
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let extent = hi - lo;
    let wanted = (n as f64 / 2.0).max(1.0);
    let cell = (extent.x * extent.y / wanted).sqrt().max(extent.max_element() / wanted).max(1e-9);
    let (sx, sy) = (((extent.x / cell) as usize + 1).min(n), ((extent.y / cell) as usize + 1).min(n));
    let bucket_of = |p: DVec2| {
        let q = ((p - lo) / cell).floor();
        ((q.x as usize).min(sx - 1), (q.y as usize).min(sy - 1))
    };
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); sx * sy];
    for (i, &p) in points.iter().enumerate() {
        let (x, y) = bucket_of(p);
        buckets[y * sx + x].push(i as u32);
    }
    let mut out = Vec::with_capacity(n);
    let mut found: Vec<(f64, u32)> = Vec::new();
    for (i, &p) in points.iter().enumerate() {
        let (x, y) = bucket_of(p);
        found.clear();
        let mut ring = 0usize;
        loop {
            let (x0, x1) = (x.saturating_sub(ring), (x + ring).min(sx - 1));
            let (y0, y1) = (y.saturating_sub(ring), (y + ring).min(sy - 1));
            for by in y0..=y1 {
                let edge_row = by + ring == y || by == y + ring;
                let columns: Vec<usize> = if edge_row {
                    (x0..=x1).collect()
                } else {
                    [x.checked_sub(ring), Some(x + ring).filter(|&c| c < sx)].into_iter().flatten().collect()
                };
                for bx in columns {
                    for &j in &buckets[by * sx + bx] {
                        if j as usize != i {
                            found.push((points[j as usize].distance_squared(p), j));
                        }
                    }
                }
            }
            // Every point within `ring` buckets is seen; those closer than
            // the ring's inner edge are final.
            let reach = ring as f64 * cell;
            let covered = x0 == 0 && y0 == 0 && x1 == sx - 1 && y1 == sy - 1;
            let sure = found.iter().filter(|(d2, _)| *d2 <= reach * reach).count();
            if sure >= k || covered {
                break;
            }
            ring += 1;
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out.push(found.iter().take(k).map(|&(_, j)| j).collect());
    }
    out
}

/// The first tours: each point to its nearest vehicle's depot (ties: the
/// lower), then each depot's points cut by angle into sectors of about
/// equal work, one per vehicle there, each sector ordered by angle.
fn sweep(problem: &Problem) -> Vec<Vec<u32>> {
    let m = problem.vehicles.len();
    let mut tours = vec![Vec::new(); m];
    let mut depots: Vec<u32> = problem.vehicles.iter().map(|v| v.depot).collect();
    depots.sort_unstable();
    depots.dedup();
    let position = |i: u32| problem.positions[i as usize];
    let mut by_depot: Vec<Vec<u32>> = vec![Vec::new(); depots.len()];
    for p in 0..problem.points as u32 {
        let best = (0..depots.len())
            .min_by(|&a, &b| {
                position(p).distance(position(depots[a])).total_cmp(&position(p).distance(position(depots[b])))
            })
            .unwrap_or(0);
        by_depot[best].push(p);
    }
    for (k, &depot) in depots.iter().enumerate() {
        let vehicles: Vec<usize> = (0..m).filter(|&r| problem.vehicles[r].depot == depot).collect();
        let centre = position(depot);
        let mut points = std::mem::take(&mut by_depot[k]);
        let angle = |p: u32| {
            let d = position(p) - centre;
            d.y.atan2(d.x)
        };
        points.sort_by(|&a, &b| angle(a).total_cmp(&angle(b)).then(a.cmp(&b)));
        // Start the sweep at the widest angular gap.
        if points.len() > 1 {
            let mut widest = (0.0, 0);
            for i in 0..points.len() {
                let next =
                    if i + 1 == points.len() { angle(points[0]) + std::f64::consts::TAU } else { angle(points[i + 1]) };
                let gap = next - angle(points[i]);
                if gap > widest.0 {
                    widest = (gap, (i + 1) % points.len());
                }
            }
            points.rotate_left(widest.1);
        }
        let work = |p: u32| 2.0 * position(p).distance(centre) / (points.len().max(1) as f64).sqrt() + 1.0;
        let total: f64 = points.iter().map(|&p| work(p)).sum();
        let share = total / vehicles.len().max(1) as f64;
        let mut acc = 0.0;
        for &p in &points {
            let slot = ((acc / share).floor() as usize).min(vehicles.len().saturating_sub(1));
            if let Some(&r) = vehicles.get(slot) {
                tours[r].push(p);
            }
            acc += work(p);
        }
    }
    tours
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(points: &[(f64, f64)], depot: (f64, f64), m: usize) -> Problem {
        let mut positions: Vec<DVec2> = points.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        positions.push(DVec2::new(depot.0, depot.1));
        let depot = points.len() as u32;
        Problem {
            positions,
            points: points.len(),
            vehicles: vec![Vehicle { depot, per_m: 1.0, hover_s: 0.0 }; m],
            own_hover_s: Vec::new(),
            matrix: None,
        }
    }

    #[test]
    fn every_point_is_in_one_tour_and_the_result_repeats() {
        let pts: Vec<(f64, f64)> = (0..60).map(|i| (f64::from(i * 37 % 101), f64::from(i * 53 % 89))).collect();
        let run = || {
            let mut s = MinMax::new(problem(&pts, (50.0, 50.0), 4), 3000, 7);
            s.run(u64::MAX);
            s.best_tours().to_vec()
        };
        let tours = run();
        let mut all: Vec<u32> = tours.concat();
        all.sort_unstable();
        assert_eq!(all, (0..60).collect::<Vec<u32>>());
        assert_eq!(tours, run());
    }

    #[test]
    fn two_points_far_apart_go_to_two_uavs() {
        let mut s = MinMax::new(problem(&[(-100.0, 0.0), (100.0, 0.0)], (0.0, 0.0), 2), 200, 1);
        s.run(u64::MAX);
        assert!((s.best_longest_s() - 200.0).abs() < 1e-9, "{}", s.best_longest_s());
    }

    #[test]
    fn the_search_improves_on_the_sweep() {
        let pts: Vec<(f64, f64)> = (0..80).map(|i| (f64::from(i * 37 % 113), f64::from(i * 71 % 97))).collect();
        let mut s = MinMax::new(problem(&pts, (0.0, 0.0), 3), 5000, 3);
        let start = s.best_longest_s();
        s.run(u64::MAX);
        assert!(s.best_longest_s() < start * 0.99, "{} vs {start}", s.best_longest_s());
    }

    #[test]
    fn neighbours_along_a_line_are_found_quickly_and_exactly() {
        let line: Vec<DVec2> = (0..20_000).map(|i| DVec2::new(f64::from(i) * 3.0, 7.0)).collect();
        let nn = nearest_neighbours(&line, 4);
        assert_eq!(nn[0], vec![1, 2, 3, 4]);
        assert_eq!(nn[10_000], vec![9_999, 10_001, 9_998, 10_002]);
    }

    #[test]
    fn neighbours_are_the_nearest() {
        let pts: Vec<DVec2> = (0..200).map(|i| DVec2::new(f64::from(i * 37 % 113), f64::from(i * 71 % 97))).collect();
        let nn = nearest_neighbours(&pts, 5);
        for (i, list) in nn.iter().enumerate() {
            let mut all: Vec<(f64, u32)> =
                (0..pts.len()).filter(|&j| j != i).map(|j| (pts[j].distance_squared(pts[i]), j as u32)).collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let want: Vec<u32> = all.iter().take(5).map(|x| x.1).collect();
            assert_eq!(list, &want, "point {i}");
        }
    }
}
