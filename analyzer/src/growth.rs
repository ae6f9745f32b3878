//! Growth attempts and successes at each node (V_g's counts, seed section V.C), kept by the
//! replay in the model every fold reads; the visibility fold (`metrics/visibility.rs`) reports
//! them per bin and per node.

/// Per-node growth counters and the running distribution of V_g.
#[derive(Debug, Default, Clone)]
pub struct Visibility {
    attempts: Vec<u32>,
    successes: Vec<u32>,
    buckets: [u64; 3],
    sites: u64,
}

/// The range of V_g: 0 for [0, 1/3), 1 for [1/3, 2/3), 2 for [2/3, 1].
fn bucket(s: u32, a: u32) -> usize {
    let (s, a) = (s as u64 * 3, a as u64);
    if s < a {
        0
    } else if s < 2 * a {
        1
    } else {
        2
    }
}

impl Visibility {
    /// A new node, not yet a growth site.
    pub fn add_node(&mut self) {
        self.attempts.push(0);
        self.successes.push(0);
    }

    /// One growth attempt at `node` (which exists); true if it is the node's first.
    pub fn attempt(&mut self, node: u32, success: bool) -> bool {
        let n = node as usize;
        let (a, s) = (self.attempts[n], self.successes[n]);
        if a > 0 {
            self.buckets[bucket(s, a)] -= 1;
        } else {
            self.sites += 1;
        }
        self.attempts[n] = a + 1;
        self.successes[n] = s + success as u32;
        self.buckets[bucket(self.successes[n], a + 1)] += 1;
        a == 0
    }

    /// (attempts, successes, V_g) of a node; V_g is `None` if it was never a growth site.
    pub fn of(&self, node: u32) -> (u32, u32, Option<f64>) {
        let (a, s) = (self.attempts[node as usize], self.successes[node as usize]);
        (a, s, (a > 0).then(|| s as f64 / a as f64))
    }

    /// Nodes used as growth sites so far.
    pub fn sites(&self) -> u64 {
        self.sites
    }

    /// The growth sites whose V_g is below 1/3, by id.
    pub fn low(&self) -> Vec<u64> {
        (0..self.attempts.len())
            .filter(|&i| self.attempts[i] > 0 && bucket(self.successes[i], self.attempts[i]) == 0)
            .map(|i| i as u64)
            .collect()
    }

    /// The growth sites whose V_g is at least 2/3, by id.
    pub fn high(&self) -> Vec<u64> {
        (0..self.attempts.len())
            .filter(|&i| self.attempts[i] > 0 && bucket(self.successes[i], self.attempts[i]) == 2)
            .map(|i| i as u64)
            .collect()
    }

    /// Growth sites with V_g in [0, 1/3), [1/3, 2/3) and [2/3, 1].
    pub fn distribution(&self) -> [u64; 3] {
        self.buckets
    }
}
