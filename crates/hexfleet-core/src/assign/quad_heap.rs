//! A max-heap with four children a node: half the levels of a binary heap,
//! and a node's children side by side in memory. Cluster formation's
//! candidate heaps are mostly read at the top and lowered there (a stale
//! score scored again), so a short path from the top pays.
//!
//! Its entries are totally ordered and equal entries are identical, so it
//! gives the same sequence of entries as any other max-heap would.

/// Children of a node.
const D: usize = 4;

/// A max-heap in a vector: the children of slot `i` are slots `4i + 1` to `4i + 4`.
#[derive(Debug, Clone, Default)]
pub(crate) struct QuadHeap<T> {
    items: Vec<T>,
}

impl<T: Ord + Copy> QuadHeap<T> {
    /// An empty heap.
    pub fn new() -> QuadHeap<T> {
        QuadHeap { items: Vec::new() }
    }

    /// A heap of `items` (in linear time).
    pub fn from_vec(items: Vec<T>) -> QuadHeap<T> {
        let mut heap = QuadHeap { items };
        for i in (0..heap.items.len().div_ceil(D)).rev() {
            heap.sift_down(i);
        }
        heap
    }

    /// The entries, in no particular order.
    pub fn into_vec(self) -> Vec<T> {
        self.items
    }

    /// How many entries it holds.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// The largest entry.
    pub fn peek(&self) -> Option<&T> {
        self.items.first()
    }

    /// The largest entry but the top: the largest of the top's children.
    pub fn second(&self) -> Option<&T> {
        self.items.get(1..self.items.len().min(1 + D)).and_then(|children| children.iter().max())
    }

    /// Adds `item`.
    pub fn push(&mut self, item: T) {
        self.items.push(item);
        self.sift_up(self.items.len() - 1);
    }

    /// Takes the largest entry out.
    pub fn pop(&mut self) -> Option<T> {
        let last = self.items.pop()?;
        match self.items.first_mut() {
            Some(top) => {
                let largest = std::mem::replace(top, last);
                self.sift_down(0);
                Some(largest)
            }
            None => Some(last),
        }
    }

    /// Puts `item` in place of the largest entry (one pass down instead of
    /// a pop and a push); nothing happens to an empty heap.
    pub fn replace_top(&mut self, item: T) {
        if let Some(top) = self.items.first_mut() {
            *top = item;
            self.sift_down(0);
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.items[i];
        while i > 0 {
            let parent = (i - 1) / D;
            if self.items[parent] >= item {
                break;
            }
            self.items[i] = self.items[parent];
            i = parent;
        }
        self.items[i] = item;
    }

    fn sift_down(&mut self, mut i: usize) {
        let n = self.items.len();
        let item = self.items[i];
        loop {
            let first = D * i + 1;
            if first >= n {
                break;
            }
            let mut largest = first;
            for child in first + 1..(first + D).min(n) {
                if self.items[child] > self.items[largest] {
                    largest = child;
                }
            }
            if self.items[largest] <= item {
                break;
            }
            self.items[i] = self.items[largest];
            i = largest;
        }
        self.items[i] = item;
    }
}

impl<T: Ord + Copy> Extend<T> for QuadHeap<T> {
    fn extend<I: IntoIterator<Item = T>>(&mut self, items: I) {
        for item in items {
            self.push(item);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    /// Pushes, pops, top replacements and rebuilds give what the standard
    /// binary heap gives, entry for entry.
    #[test]
    fn gives_the_entries_of_a_binary_heap_in_the_same_order() {
        let mut state = 11u64;
        let mut next = |n: u64| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) % n
        };
        let (mut quad, mut binary) = (QuadHeap::new(), BinaryHeap::new());
        for round in 0..20_000 {
            match next(10) {
                0..=4 => {
                    let item = (next(500), next(3));
                    quad.push(item);
                    binary.push(item);
                }
                5..=6 => assert_eq!(quad.pop(), binary.pop()),
                7 => {
                    let item = (next(500), next(3));
                    quad.replace_top(item);
                    if binary.pop().is_some() {
                        binary.push(item);
                    }
                }
                8 => {
                    let mut rest = binary.clone();
                    rest.pop();
                    assert_eq!(quad.second(), rest.peek());
                }
                _ if round % 1000 == 9 => quad = QuadHeap::from_vec(quad.into_vec()),
                _ => {}
            }
            assert_eq!(quad.len(), binary.len());
            assert_eq!(quad.peek(), binary.peek());
        }
        while let Some(item) = binary.pop() {
            assert_eq!(quad.pop(), Some(item));
        }
        assert_eq!(quad.pop(), None);
    }
}
