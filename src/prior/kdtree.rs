//! A k-d tree for the textural prior's nearest-neighbour search: exact
//! search, or the approximate best-bin-first search (Beis & Lowe) that
//! stops after a fixed number of leaves, so a query costs about the
//! tree's depth plus a constant, whatever the database's size.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

const LEAF: usize = 8;

#[derive(Debug, Clone)]
enum Node {
    Leaf { start: usize, end: usize },
    Split { dim: usize, value: f32, left: usize, right: usize },
}

/// The tree over `n` points of `dim` coordinates (row-major, owned).
#[derive(Debug, Clone)]
pub struct KdTree {
    dim: usize,
    points: Vec<f32>,
    /// Point indices, grouped by leaf.
    order: Vec<usize>,
    nodes: Vec<Node>,
}

/// A distance ordered totally (`total_cmp`), so that the heap's order is one order.
struct Key(f32);
impl PartialEq for Key {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == std::cmp::Ordering::Equal
    }
}
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// The `k` nearest seen so far: a max-heap on distance, capped at `k`.
struct Nearest {
    k: usize,
    heap: BinaryHeap<(Key, usize)>,
}

impl Nearest {
    fn new(k: usize) -> Nearest {
        Nearest { k, heap: BinaryHeap::with_capacity(k + 1) }
    }

    fn full(&self) -> bool {
        self.heap.len() == self.k
    }

    /// The distance a point must beat to get in (∞ until `k` are held).
    fn worst(&self) -> f32 {
        if self.full() {
            self.heap.peek().map_or(f32::INFINITY, |b| b.0 .0)
        } else {
            f32::INFINITY
        }
    }

    fn offer(&mut self, d: f32, i: usize) {
        if !self.full() {
            self.heap.push((Key(d), i));
        } else if d < self.worst() {
            self.heap.pop();
            self.heap.push((Key(d), i));
        }
    }

    /// Nearest first (ties by index).
    fn into_sorted(self) -> Vec<(f32, usize)> {
        let mut out: Vec<(f32, usize)> = self.heap.into_iter().map(|(Key(d), i)| (d, i)).collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out
    }
}

impl KdTree {
    /// Builds the tree: each node splits its points at the median of the
    /// coordinate where they spread most.
    pub fn build(points: Vec<f32>, dim: usize) -> KdTree {
        assert!(dim > 0 && points.len() % dim == 0, "points must be whole rows of {dim}");
        let n = points.len() / dim;
        let mut t = KdTree { dim, points, order: (0..n).collect(), nodes: Vec::new() };
        if n > 0 {
            t.build_node(0, n);
        }
        t
    }

    fn build_node(&mut self, start: usize, end: usize) -> usize {
        let id = self.nodes.len();
        if end - start <= LEAF {
            self.nodes.push(Node::Leaf { start, end });
            return id;
        }
        let d = self.dim;
        let mut best = (0usize, -1.0f32);
        for k in 0..d {
            let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
            for &i in &self.order[start..end] {
                let v = self.points[i * d + k];
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if hi - lo > best.1 {
                best = (k, hi - lo);
            }
        }
        let k = best.0;
        let mid = (start + end) / 2;
        let pts = &self.points;
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| pts[a * d + k].total_cmp(&pts[b * d + k]));
        let value = self.points[self.order[mid] * d + k];
        self.nodes.push(Node::Leaf { start, end });
        let left = self.build_node(start, mid);
        let right = self.build_node(mid, end);
        self.nodes[id] = Node::Split { dim: k, value, left, right };
        id
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Coordinates of point `i`.
    pub fn point(&self, i: usize) -> &[f32] {
        &self.points[i * self.dim..(i + 1) * self.dim]
    }

    fn dist2(&self, i: usize, q: &[f32]) -> f32 {
        self.point(i).iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum()
    }

    /// The `k` nearest points to `q` as (squared distance, index), nearest
    /// first. `max_leaves`: leaves examined before stopping (`None`: exact).
    pub fn knn(&self, q: &[f32], k: usize, max_leaves: Option<usize>) -> Vec<(f32, usize)> {
        if self.nodes.is_empty() || k == 0 {
            return Vec::new();
        }
        let mut best = Nearest::new(k);
        let mut queue: BinaryHeap<Reverse<(Key, usize)>> = BinaryHeap::new();
        queue.push(Reverse((Key(0.0), 0)));
        let mut leaves = 0usize;
        while let Some(Reverse((Key(bound), mut node))) = queue.pop() {
            if bound >= best.worst() || (best.full() && max_leaves.is_some_and(|m| leaves >= m)) {
                break;
            }
            // Descend to a leaf, queueing the far sides with their bounds.
            loop {
                match self.nodes[node] {
                    Node::Split { dim, value, left, right } => {
                        let diff = q[dim] - value;
                        let (near, far) = if diff < 0.0 { (left, right) } else { (right, left) };
                        queue.push(Reverse((Key(bound.max(diff * diff)), far)));
                        node = near;
                    }
                    Node::Leaf { start, end } => {
                        for &i in &self.order[start..end] {
                            best.offer(self.dist2(i, q), i);
                        }
                        leaves += 1;
                        break;
                    }
                }
            }
        }
        best.into_sorted()
    }

    /// The `k` nearest by looking at every point (the reference the tree is
    /// checked and raced against).
    pub fn brute_force(&self, q: &[f32], k: usize) -> Vec<(f32, usize)> {
        if k == 0 {
            return Vec::new();
        }
        let mut best = Nearest::new(k);
        for i in 0..self.len() {
            best.offer(self.dist2(i, q), i);
        }
        best.into_sorted()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(n: usize, d: usize, seed: u64) -> Vec<f32> {
        let mut s = seed;
        (0..n * d)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 40) as f32 / (1u64 << 24) as f32
            })
            .collect()
    }

    #[test]
    fn exact_search_equals_brute_force() {
        let t = KdTree::build(points(3000, 6, 7), 6);
        for (i, q) in points(50, 6, 99).chunks(6).enumerate() {
            let a = t.knn(q, 5, None);
            let b = t.brute_force(q, 5);
            assert_eq!(
                a.iter().map(|x| x.1).collect::<Vec<_>>(),
                b.iter().map(|x| x.1).collect::<Vec<_>>(),
                "query {i}"
            );
        }
    }

    #[test]
    fn approximate_search_finds_most_true_neighbours() {
        let t = KdTree::build(points(20000, 8, 3), 8);
        let (mut hit, mut all) = (0, 0);
        for q in points(100, 8, 5).chunks(8) {
            let truth: Vec<usize> = t.brute_force(q, 8).iter().map(|x| x.1).collect();
            let got = t.knn(q, 8, Some(64));
            assert_eq!(got.len(), 8);
            hit += got.iter().filter(|g| truth.contains(&g.1)).count();
            all += 8;
        }
        let recall = hit as f32 / all as f32;
        assert!(recall > 0.6, "recall {recall}");
    }

    #[test]
    fn small_and_empty_trees() {
        let t = KdTree::build(vec![1.0, 2.0, 3.0, 4.0], 2);
        assert_eq!(t.knn(&[3.1, 4.0], 5, Some(1)).iter().map(|x| x.1).collect::<Vec<_>>(), vec![1, 0]);
        assert!(KdTree::build(Vec::new(), 3).knn(&[0.0; 3], 2, None).is_empty());
    }
}
