//! The folds on a live stream: a recorder that hands each event to a [`Replay`] as the planner
//! makes it gets the same bins and nodes as the analysis of the log file of the same run, and
//! every bin is final (but for its stage, which needs the whole series) the moment it closes.

use planscope_analyzer::config::Config;
use planscope_analyzer::fold::Findings;
use planscope_analyzer::replay::analyze;
use planscope_analyzer::report::Bin;
use planscope_analyzer::stream::{Replay, Setup};
use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::record::{Feedback, Recorder};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, Event, RunEnd, RunStart};

/// Replays events as they are recorded, stamped as the MCAP recorder stamps them under the
/// logical clock (sequence from 1, log time = sequence); keeps each bin as it was when it
/// closed.
struct Live<'a> {
    config: &'a Config,
    replay: Option<Replay>,
    sequence: u32,
    as_closed: Vec<Bin>,
    findings: Option<Findings>,
}

impl Feedback for Live<'_> {}

impl Recorder for Live<'_> {
    fn begin(&mut self, start: &RunStart) {
        let goal = start
            .goal_region
            .as_ref()
            .map(|g| (g.center.clone(), g.radius));
        self.replay = Some(Replay::new(Setup {
            start,
            config: self.config,
            goal,
            offline: None,
            region_rows: true,
            classes: true,
        }));
    }

    fn record(&mut self, event: Event) {
        let replay = self.replay.as_mut().unwrap();
        self.sequence += 1;
        replay
            .push(self.sequence, self.sequence as u64, &event)
            .unwrap();
        let bins = replay.bins();
        if bins.len() > self.as_closed.len() {
            self.as_closed.push(bins.last().unwrap().clone());
        }
    }

    fn end(&mut self, end: &RunEnd) {
        let mut replay = self.replay.take().unwrap();
        replay.end(end.clone());
        self.findings = Some(replay.finish());
    }
}

#[test]
fn live_folds_match_the_logs_analysis() {
    let dir = tempfile::tempdir().unwrap();
    for (problem, planner) in [("rigid-maze", "basic-prm"), ("planar-box", "rrt-connect")] {
        let p = Problem::open(problem).unwrap();
        let info = planners::planner(planner).unwrap();
        let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
        let cfg = RunConfig {
            seed: 4,
            max_nodes: Some(300),
            ..RunConfig::default()
        };
        let path = dir.path().join(format!("{planner}.mcap"));
        session::record(&p, info, &params, &cfg, Clock::Logical, Some(&path)).unwrap();
        // The live replay here has no offline tester, so both sides use p = 0 (the default
        // `auto` would give the tree log p = 1 in the file's analysis).
        let config = Config::load(None, &["node.expansion_probability=0".into()]).unwrap();
        let file = analyze(&path, &config).unwrap();

        let mut live = Live {
            config: &config,
            replay: None,
            sequence: 0,
            as_closed: Vec::new(),
            findings: None,
        };
        session::run(info, &params, &p, &cfg, &mut live).unwrap();
        let found = live.findings.take().unwrap();
        assert!(found.bins.len() > 5, "{planner}: {} bins", found.bins.len());
        assert_eq!(found.bins, file.bins, "{planner} on {problem}: bins");
        assert_eq!(found.nodes, file.nodes, "{planner} on {problem}: nodes");
        assert_eq!(
            found.regions, file.regions,
            "{planner} on {problem}: regions"
        );
        // Every bin but the one closed at the end was final when it closed.
        let closed = live.as_closed.len();
        assert_eq!(closed + 1, found.bins.len(), "{planner}");
        for (then, now) in live.as_closed.iter().zip(&found.bins) {
            // Stages are labelled at the end (the stay-below rule needs the whole log).
            let now = Bin {
                stage: None,
                stage_first_fall: None,
                stage_stay_below: None,
                ..now.clone()
            };
            assert_eq!(
                then, &now,
                "{planner}: bin {} changed after it closed",
                then.bin
            );
        }
    }
}
