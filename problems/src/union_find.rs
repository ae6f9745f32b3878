//! Union-find over dense node ids (path halving, the smaller id as representative).

/// Disjoint sets over the ids `0..len`.
#[derive(Debug, Default, Clone)]
pub struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    /// Adds the next id as a set of its own.
    pub fn push(&mut self) {
        self.parent.push(self.parent.len());
    }

    /// Number of ids.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// Whether there are no ids.
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// Representative of `x`'s set.
    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Joins the sets of `a` and `b`; returns whether they were apart.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
        ra != rb
    }
}

#[cfg(test)]
mod tests {
    use super::UnionFind;

    #[test]
    fn joins_and_keeps_the_smaller_representative() {
        let mut uf = UnionFind::default();
        for _ in 0..5 {
            uf.push();
        }
        assert!(uf.union(3, 1));
        assert!(uf.union(4, 3));
        assert!(!uf.union(1, 4));
        assert_eq!(uf.find(4), 1);
        assert_ne!(uf.find(0), uf.find(2));
        assert_eq!(uf.len(), 5);
    }
}
