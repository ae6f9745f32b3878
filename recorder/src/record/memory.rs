//! A recorder that keeps every event in memory and checks the invariants of
//! [`super`] as they arrive.

use super::{Feedback, Recorder};
use planscope_schemas::{Event, RunEnd, RunStart};

/// Keeps every event in memory, and every broken invariant (see [`super`]) in `violations`.
#[derive(Debug, Default, Clone)]
pub struct MemoryRecorder {
    /// The run's `/run/start`, once begun.
    pub start: Option<RunStart>,
    /// Events in the order they were recorded.
    pub events: Vec<Event>,
    /// The run's totals, once ended.
    pub end: Option<RunEnd>,
    /// Broken invariants, one line each with the event's index.
    pub violations: Vec<String>,
    samples_valid: Vec<bool>,
    node_tree: Vec<Option<u32>>,
    /// Nodes taken out (`/nodes/removed`).
    removed: std::collections::BTreeSet<u64>,
    /// Edges placed unchecked and still in the graph, smaller end first.
    unchecked: std::collections::BTreeSet<(u64, u64)>,
}

impl MemoryRecorder {
    fn check(&mut self, event: &Event) -> Result<(), String> {
        let nodes = self.node_tree.len() as u64;
        let removed = &self.removed;
        let node = |n: u64, what: &str| {
            if n >= nodes {
                Err(format!("{what} {n} is not a node yet ({nodes} nodes)"))
            } else if removed.contains(&n) {
                Err(format!("{what} {n} was removed"))
            } else {
                Ok(())
            }
        };
        if self.start.is_none() {
            return Err("event before begin".into());
        }
        if self.end.is_some() {
            return Err("event after end".into());
        }
        match event {
            Event::Sample(s) => {
                if s.id != self.samples_valid.len() as u64 {
                    return Err(format!("sample id {} is not the next id", s.id));
                }
                self.samples_valid.push(s.valid);
            }
            Event::Node(n) => {
                if n.node != nodes {
                    return Err(format!("node id {} is not the next id ({nodes})", n.node));
                }
                if let Some(s) = n.sample {
                    if !self.samples_valid.get(s as usize).copied().unwrap_or(false) {
                        return Err(format!(
                            "node {}'s sample {s} is not an earlier valid sample",
                            n.node
                        ));
                    }
                }
                if let Some(p) = n.parent {
                    node(p, "parent")?;
                    if n.tree.is_none() || self.node_tree[p as usize] != n.tree {
                        return Err(format!("node {}'s parent {p} is not in its tree", n.node));
                    }
                }
                self.node_tree.push(n.tree);
            }
            Event::Edge(e) => {
                node(e.from, "edge from")?;
                match (e.to, &e.target) {
                    (Some(to), None) => node(to, "edge to")?,
                    (None, Some(_)) => {}
                    _ => return Err("an edge names exactly one of `to` and `target`".into()),
                }
                if e.added && !(e.success && e.to.is_some()) {
                    return Err("an added edge is a successful motion between nodes".into());
                }
                if e.unchecked {
                    if !(e.added && e.checks == 0) {
                        return Err("an unchecked edge is added, with no checks spent".into());
                    }
                    let to = e.to.unwrap_or(e.from);
                    self.unchecked.insert((e.from.min(to), e.from.max(to)));
                }
            }
            Event::EdgeChecked(c) => {
                node(c.from, "checked edge from")?;
                node(c.to, "checked edge to")?;
                let key = (c.from.min(c.to), c.from.max(c.to));
                if !self.unchecked.contains(&key) {
                    return Err(format!(
                        "edge {}-{} is checked, but no unchecked edge joins them",
                        c.from, c.to
                    ));
                }
                if !c.valid {
                    self.unchecked.remove(&key);
                }
            }
            Event::NodeRemoved(r) => {
                node(r.node, "removed node")?;
                self.removed.insert(r.node);
                self.unchecked.retain(|&(a, b)| a != r.node && b != r.node);
            }
            Event::Growth(g) => {
                node(g.site, "growth site")?;
                if self.node_tree[g.site as usize] != g.tree {
                    return Err(format!(
                        "growth site {} is not in tree {:?}",
                        g.site, g.tree
                    ));
                }
                if let Some(n) = g.new_node {
                    node(n, "new node")?;
                    if self.node_tree[n as usize] != g.tree {
                        return Err(format!("new node {n} is not in tree {:?}", g.tree));
                    }
                }
            }
            Event::Query(q) => {
                for &n in &q.path {
                    node(n, "path node")?;
                }
            }
            Event::Phase(p) => {
                if p.nodes != nodes || p.samples != self.samples_valid.len() as u64 {
                    return Err(format!(
                        "phase {} starts at {} nodes and {} samples, not at the {nodes} nodes and {} samples recorded",
                        p.phase,
                        p.nodes,
                        p.samples,
                        self.samples_valid.len()
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Keeps events; answers nothing.
impl Feedback for MemoryRecorder {}

impl Recorder for MemoryRecorder {
    fn begin(&mut self, start: &RunStart) {
        if self.start.is_some() {
            self.violations.push("begin twice".into());
        }
        self.start = Some(start.clone());
    }

    fn record(&mut self, event: Event) {
        if let Err(why) = self.check(&event) {
            let at = self.events.len();
            self.violations
                .push(format!("event {at} ({}): {why}", event.topic()));
        }
        self.events.push(event);
    }

    fn end(&mut self, end: &RunEnd) {
        if self.start.is_none() || self.end.is_some() {
            self.violations.push("end without begin, or twice".into());
        }
        self.end = Some(end.clone());
    }
}
