//! The neighbourhood of points: the Gabriel graph of their Delaunay
//! triangulation (by the `spade` crate, exact predicates).
//!
//! A Delaunay edge `ab` is a Gabriel edge when no other point lies in the
//! closed circle with diameter `ab`; it suffices to look at the (at most
//! two) points opposite it in the triangulation: the edge stays when both
//! see it under an angle below 90° (`(a − c)·(b − c) > 0`, with a relative
//! tolerance of 1e-9 so that a point exactly on the circle, as across a
//! square, removes it). The graph is connected (it holds the Euclidean
//! minimum spanning tree); on a hexagonal lattice it is the hexagonal
//! adjacency. Points all on one line are joined in their order along it.
//!
//! It also gives the lower bound of a points mission
//! ([`PointGraph::total_bound_m`]).

use glam::DVec2;
use spade::{DelaunayTriangulation, Point2, Triangulation};

use crate::error::PointsError;

/// The Gabriel graph of a set of points, as adjacency lists.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointGraph {
    /// `targets[offsets[p]..offsets[p + 1]]` are `p`'s neighbours, ascending.
    offsets: Vec<u32>,
    targets: Vec<u32>,
}

impl PointGraph {
    /// The graph of `points` (distinct; [`super::validate`] checks).
    pub fn new(points: &[DVec2]) -> Result<PointGraph, PointsError> {
        let edges = gabriel_edges(points)?;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for &(a, b) in &edges {
            lists[a as usize].push(b);
            lists[b as usize].push(a);
        }
        let mut offsets = Vec::with_capacity(points.len() + 1);
        let mut targets = Vec::with_capacity(2 * edges.len());
        offsets.push(0);
        for mut list in lists {
            list.sort_unstable();
            list.dedup();
            targets.extend(list);
            offsets.push(targets.len() as u32);
        }
        Ok(PointGraph { offsets, targets })
    }

    /// The neighbours of point `p`, ascending.
    pub fn neighbours(&self, p: u32) -> &[u32] {
        let p = p as usize;
        match (self.offsets.get(p), self.offsets.get(p + 1)) {
            (Some(&a), Some(&b)) => &self.targets[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Whether `a` and `b` are neighbours.
    pub fn adjacent(&self, a: u32, b: u32) -> bool {
        self.neighbours(a).binary_search(&b).is_ok()
    }

    /// Every edge once, `(a, b)` with `a < b`.
    pub fn edges(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..self.offsets.len().saturating_sub(1) as u32)
            .flat_map(move |a| self.neighbours(a).iter().filter(move |&&b| b > a).map(move |&b| (a, b)))
    }

    /// A lower bound on the summed length of closed tours from `depots`
    /// that visit every point `open` keeps: with the depots taken as one
    /// node `S` (joined to each point at its nearest depot's distance),
    /// the tours' union is connected, and dropping one depot leg of each
    /// leaves a spanning tree of the points and `S`. So the sum is at
    /// least that minimum spanning tree `T` plus, per tour flown, `δ`
    /// (the shortest depot-to-point distance). Returns `(T, δ)`.
    ///
    /// Over every point the tree's point-to-point edges are Gabriel edges
    /// (an MST edge has no point in its diametral circle), so Kruskal over
    /// this graph's edges and the `S` edges finds it in O(n log n); over a
    /// subset (a re-plan's open points) Prim's O(k²) on the subset does,
    /// up to 20,000 points (beyond, `T` is taken as 0: still a bound).
    pub fn total_bound_m(&self, points: &[DVec2], depots: &[DVec2], open: &dyn Fn(u32) -> bool) -> (f64, f64) {
        let n = points.len();
        let to_depot: Vec<f64> =
            points.iter().map(|&p| depots.iter().map(|&d| d.distance(p)).fold(f64::INFINITY, f64::min)).collect();
        let kept: Vec<u32> = (0..n as u32).filter(|&p| open(p)).collect();
        let delta = kept.iter().map(|&p| to_depot[p as usize]).fold(f64::INFINITY, f64::min);
        if kept.is_empty() || !delta.is_finite() {
            return (0.0, 0.0);
        }
        let tree = if kept.len() == n {
            let mut edges: Vec<(f64, u32, u32)> =
                self.edges().map(|(a, b)| (points[a as usize].distance(points[b as usize]), a, b)).collect();
            // `S` is node n.
            edges.extend((0..n as u32).map(|p| (to_depot[p as usize], p, n as u32)));
            edges.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            let mut sets = DisjointSets::new(n + 1);
            edges.iter().filter(|&&(_, a, b)| sets.union(a as usize, b as usize)).map(|e| e.0).sum()
        } else if kept.len() <= 20_000 {
            prim(points, &kept, &to_depot)
        } else {
            0.0
        };
        (tree, delta)
    }
}

/// Prim's algorithm over `kept` points and `S` (O(k²)).
fn prim(points: &[DVec2], kept: &[u32], to_depot: &[f64]) -> f64 {
    let mut best: Vec<f64> = kept.iter().map(|&p| to_depot[p as usize]).collect();
    let mut done = vec![false; kept.len()];
    let mut total = 0.0;
    for _ in 0..kept.len() {
        let Some(i) =
            (0..kept.len()).filter(|&i| !done[i]).min_by(|&a, &b| best[a].total_cmp(&best[b]).then(a.cmp(&b)))
        else {
            break;
        };
        done[i] = true;
        total += best[i];
        let pi = points[kept[i] as usize];
        for j in 0..kept.len() {
            if !done[j] {
                best[j] = best[j].min(pi.distance(points[kept[j] as usize]));
            }
        }
    }
    total
}

/// Union-find with path halving.
struct DisjointSets(Vec<usize>);

impl DisjointSets {
    fn new(n: usize) -> DisjointSets {
        DisjointSets((0..n).collect())
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }

    /// Joins the sets of `a` and `b`; whether they were apart.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.0[ra.max(rb)] = ra.min(rb);
        true
    }
}

/// The Gabriel edges of `points`, each `(a, b)` with `a < b`, ascending.
pub fn gabriel_edges(points: &[DVec2]) -> Result<Vec<(u32, u32)>, PointsError> {
    if points.len() < 2 {
        return Ok(Vec::new());
    }
    let vertices: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p.x, p.y)).collect();
    let triangulation = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(vertices)
        .map_err(|e| PointsError::File(format!("the points cannot be triangulated: {e:?}")))?;
    if triangulation.num_vertices() != points.len() {
        return Err(PointsError::File("the points cannot be triangulated: two of them coincide".into()));
    }
    let mut edges = Vec::new();
    if triangulation.all_vertices_on_line() {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let (first, last) = (points[0], points[points.len() - 1]);
        let axis = if first.distance(last) > 0.0 { last - first } else { DVec2::X };
        order.sort_by(|&a, &b| {
            (points[a as usize] - first).dot(axis).total_cmp(&(points[b as usize] - first).dot(axis)).then(a.cmp(&b))
        });
        for w in order.windows(2) {
            edges.push((w[0].min(w[1]), w[0].max(w[1])));
        }
        edges.sort_unstable();
        return Ok(edges);
    }
    for edge in triangulation.undirected_edges() {
        let [from, to] = edge.vertices();
        let (a, b) = (from.index(), to.index());
        let (pa, pb) = (points[a], points[b]);
        let directed = edge.as_directed();
        let sees_it = |c: Option<usize>| {
            c.is_none_or(|c| {
                let (u, v) = (pa - points[c], pb - points[c]);
                u.dot(v) > 1e-9 * u.length() * v.length()
            })
        };
        let left = directed.opposite_vertex().map(|v| v.index());
        let right = directed.rev().opposite_vertex().map(|v| v.index());
        if sees_it(left) && sees_it(right) {
            edges.push((a.min(b) as u32, a.max(b) as u32));
        }
    }
    edges.sort_unstable();
    Ok(edges)
}

/// The points of `points` that would be Gabriel neighbours of `extra`
/// were it one of them (a base's first candidates), ascending.
pub fn neighbours_of(points: &[DVec2], extra: DVec2) -> Result<Vec<u32>, PointsError> {
    if let Some(same) = points.iter().position(|&p| p.distance(extra) < super::SAME_POSITION_M) {
        // A base on a point: that point's own neighbours and the point.
        let mut all = neighbours_of(&[&points[..same], &points[same + 1..]].concat(), extra)?;
        for v in &mut all {
            if *v >= same as u32 {
                *v += 1;
            }
        }
        all.push(same as u32);
        all.sort_unstable();
        return Ok(all);
    }
    let mut with: Vec<DVec2> = points.to_vec();
    with.push(extra);
    let me = points.len() as u32;
    Ok(gabriel_edges(&with)?.into_iter().filter_map(|(a, b)| if b == me { Some(a) } else { None }).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Grid, GridSpec, Layout};

    #[test]
    fn on_a_hexagonal_lattice_the_graph_is_the_hexagonal_adjacency() {
        for (side, layout) in [(300.0, Layout::Paper), (260.0, Layout::Cover), (90.0, Layout::Paper)] {
            let grid = Grid::new(&GridSpec { length_m: side, width_m: side * 0.7, radius_m: 20.0, layout }).unwrap();
            let graph = PointGraph::new(grid.centres()).unwrap();
            for c in 0..grid.len() as u32 {
                let mut hex: Vec<u32> = grid.neighbours(c).collect();
                hex.sort_unstable();
                assert_eq!(graph.neighbours(c), hex.as_slice(), "cell {c} of {side} m {layout:?}");
            }
        }
    }

    #[test]
    fn squares_lose_their_diagonals_and_lines_are_chained() {
        let square: Vec<DVec2> = (0..9).map(|i| DVec2::new(f64::from(i % 3), f64::from(i / 3))).collect();
        let graph = PointGraph::new(&square).unwrap();
        assert_eq!(graph.edges().count(), 12);
        assert_eq!(graph.neighbours(4), &[1, 3, 5, 7]);
        let line = [DVec2::new(3.0, 3.0), DVec2::new(1.0, 1.0), DVec2::new(2.0, 2.0)];
        let graph = PointGraph::new(&line).unwrap();
        assert_eq!(graph.edges().collect::<Vec<_>>(), vec![(0, 2), (1, 2)]);
    }

    #[test]
    fn the_spanning_bound_is_the_tree_and_the_nearest_depot() {
        let pts = [DVec2::new(10.0, 0.0), DVec2::new(20.0, 0.0), DVec2::new(20.0, 5.0)];
        let graph = PointGraph::new(&pts).unwrap();
        let (tree, delta) = graph.total_bound_m(&pts, &[DVec2::ZERO], &|_| true);
        assert!((tree - 25.0).abs() < 1e-12 && (delta - 10.0).abs() < 1e-12, "{tree} {delta}");
        let (sub, _) = graph.total_bound_m(&pts, &[DVec2::ZERO], &|p| p != 1);
        assert!((sub - (10.0 + 125f64.sqrt())).abs() < 1e-12, "{sub}");
    }
}
