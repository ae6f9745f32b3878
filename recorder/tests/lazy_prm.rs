//! Lazy PRM (contract 2.4): edges placed unchecked, only those on candidate start-goal paths
//! checked, the invalid ones taken out; witness queries solved through checked edges only.

use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::record::MemoryRecorder;
use planscope_recorder::Problem;
use planscope_schemas::{Event, StopReason};
use std::collections::BTreeSet;

#[test]
fn lazy_prm_checks_only_path_edges_and_queries_use_checked_ones() {
    let p = Problem::open("planar-box").unwrap();
    let info = planners::planner("lazy-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
    let mut solved_runs = 0;
    for seed in 1..=3 {
        let cfg = RunConfig {
            seed,
            max_nodes: Some(3000),
            stop_when_solved: true,
            timing: false,
            ..RunConfig::default()
        };
        let mut rec = MemoryRecorder::default();
        let end = planscope_recorder::session::run(info, &params, &p, &cfg, &mut rec).unwrap();
        assert!(
            rec.violations.is_empty(),
            "seed {seed}: {:?}",
            rec.violations
        );
        let key = |a: u64, b: u64| (a.min(b), a.max(b));
        // The graph a query may use: edges whose motions were checked valid.
        let (mut unchecked, mut checked) = (BTreeSet::new(), BTreeSet::new());
        let (mut placed, mut invalid, mut checks_seen) = (0, 0, 0u64);
        for e in &rec.events {
            match e {
                Event::Edge(x) if x.unchecked => {
                    placed += 1;
                    unchecked.insert(key(x.from, x.to.unwrap()));
                }
                Event::Edge(x) => {
                    checks_seen += x.checks;
                    if x.added {
                        checked.insert(key(x.from, x.to.unwrap()));
                    }
                }
                Event::EdgeChecked(c) => {
                    checks_seen += c.checks;
                    assert!(unchecked.remove(&key(c.from, c.to)), "seed {seed}: {c:?}");
                    if c.valid {
                        checked.insert(key(c.from, c.to));
                    } else {
                        invalid += 1;
                    }
                }
                Event::Sample(s) => checks_seen += s.checks,
                Event::Query(q) if q.solved => {
                    for w in q.path.windows(2) {
                        assert!(
                            checked.contains(&key(w[0], w[1])),
                            "seed {seed}: query {} through the unchecked {w:?}",
                            q.name
                        );
                    }
                }
                _ => {}
            }
        }
        assert_eq!(checks_seen, end.counts.checks, "seed {seed}");
        assert!(
            placed > 10 * (invalid + 1),
            "seed {seed}: {placed} placed, {invalid} invalid"
        );
        assert!(invalid > 0, "seed {seed}: the gap's wall cut no edge");
        // `/run/end` counts the log's graph: placed, minus the invalid ones.
        assert_eq!(
            end.counts.edges_added,
            (unchecked.len() + checked.len()) as u64,
            "seed {seed}"
        );
        solved_runs += (end.stop_reason == StopReason::Solved) as u32;
    }
    // Seeds 1 and 3 solve planar-box's narrow gap within 800 nodes; seed 2 not within 3000.
    assert!(solved_runs >= 2, "lazy-prm solved {solved_runs} of 3 runs");
}
