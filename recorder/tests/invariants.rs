//! Every registered planner keeps the invariants the analyzer relies on (checked by the memory
//! recorder), and the checker itself catches a broken one.

use planscope_recorder::planners::{self, Params, RunConfig, PLANNERS};
use planscope_recorder::record::{MemoryRecorder, Recorder};
use planscope_recorder::Problem;
use planscope_schemas::{Event, NodeAdded, Sample};

#[test]
fn every_planner_keeps_the_recorder_invariants() {
    for problem in ["planar-box", "rigid-windows"] {
        let p = Problem::open(problem).unwrap();
        for info in PLANNERS {
            let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
            let cfg = RunConfig {
                seed: 5,
                max_nodes: Some(60),
                max_iterations: Some(3000),
                timing: false,
                ..RunConfig::default()
            };
            let mut rec = MemoryRecorder::default();
            let end = planscope_recorder::session::run(info, &params, &p, &cfg, &mut rec).unwrap();
            let at = format!("{} on {problem}", info.name);
            assert!(rec.violations.is_empty(), "{at}: {:?}", rec.violations);
            assert!(
                rec.start.is_some() && rec.end.as_ref() == Some(&end),
                "{at}"
            );
            let nodes = rec
                .events
                .iter()
                .filter(|e| matches!(e, Event::Node(_)))
                .count();
            assert_eq!(nodes as u64, end.counts.nodes, "{at}");
            assert!(nodes > 1, "{at}: the run made {nodes} nodes");
            // A purpose outside the list still reads; it only costs every reader a copy.
            for e in &rec.events {
                let p = match e {
                    Event::Sample(s) => &s.purpose,
                    Event::Edge(m) => &m.purpose,
                    Event::EdgeChecked(m) => &m.purpose,
                    Event::NodeRemoved(m) => &m.purpose,
                    _ => continue,
                };
                assert!(
                    planscope_schemas::PURPOSES.contains(&p.as_ref()),
                    "{at}: purpose {p:?} is not in planscope_schemas::PURPOSES"
                );
            }
        }
    }
}

#[test]
fn the_memory_recorder_reports_broken_invariants() {
    let p = Problem::open("planar-box").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
    let start = planscope_recorder::session::run_start(
        &p,
        info,
        &params,
        1,
        planscope_schemas::Clock::Logical,
    )
    .unwrap();
    let mut rec = MemoryRecorder::default();
    rec.record(Event::Sample(sample(0)));
    rec.begin(&start);
    rec.record(Event::Sample(sample(0)));
    rec.record(Event::Node(NodeAdded {
        node: 1,
        sample: Some(0),
        iteration: 0,
        config: vec![0.0; 3],
        tree: None,
        parent: None,
    }));
    assert_eq!(rec.violations.len(), 2, "{:?}", rec.violations);
    assert!(rec.violations[0].contains("before begin"));
    assert!(rec.violations[1].contains("node id 1 is not the next id"));
}

#[test]
fn none_records_nothing_and_some_records_everything() {
    let mut none: Option<MemoryRecorder> = None;
    assert!(!none.enabled());
    none.record(Event::Sample(sample(0)));
    let mut some = Some(MemoryRecorder::default());
    assert!(some.enabled());
    some.record(Event::Sample(sample(0)));
    let mut boxed: Box<dyn Recorder> = Box::new(MemoryRecorder::default());
    assert!(boxed.enabled());
    boxed.record(Event::Sample(sample(1)));
    assert_eq!(some.unwrap().events.len(), 1);
}

fn sample(id: u64) -> Sample {
    Sample {
        id,
        iteration: 0,
        config: vec![0.0; 3],
        valid: true,
        purpose: "node".into(),
        checks: 1,
    }
}
