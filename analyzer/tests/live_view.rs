//! What the live analysis hands a planner at each bin's end: the stage always, and the
//! visibility lists only when the planner says it reads them (building them walks every growth
//! site at every bin, which a run nobody reads skips).

use planscope_analyzer::config::Config;
use planscope_analyzer::live::LiveAnalysis;
use planscope_recorder::planners::{self, Params, RunConfig};
use planscope_recorder::record::{Feedback, LiveView, Recorder};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Event, RunStart};

/// Runs the live analysis as `record --stop-at` does (the planner's thread takes each bin's
/// snapshot), keeping the last view it was handed.
struct Reader {
    config: Config,
    read_live: bool,
    live: Option<LiveAnalysis>,
    last: Option<LiveView>,
}

impl Feedback for Reader {}

impl Recorder for Reader {
    fn begin(&mut self, start: &RunStart) {
        let config = self.config.for_run(start);
        // Learning decay (the last stage), under a window no 400-node run closes.
        let live = LiveAnalysis::new(start, None, &config, Some(2), self.read_live).unwrap();
        self.live = Some(live);
    }

    fn record(&mut self, event: Event) {
        let live = self.live.as_mut().unwrap();
        live.record(event);
        self.last = live.view();
    }
}

fn last_view(read_live: bool) -> LiveView {
    let p = Problem::open("rigid-maze").unwrap();
    let info = planners::planner("basic-prm").unwrap();
    let params = Params::resolve(info.name, info.params, &p, &[]).unwrap();
    let cfg = RunConfig {
        seed: 2,
        max_nodes: Some(400),
        ..RunConfig::default()
    };
    let config = Config::load(
        None,
        &[
            "global.window=200".into(),
            "node.expansion_probability=0".into(),
        ],
    )
    .unwrap();
    let mut r = Reader {
        config,
        read_live,
        live: None,
        last: None,
    };
    session::run(info, &params, &p, &cfg, &mut r).unwrap();
    r.live.take().unwrap().finish();
    r.last.unwrap()
}

#[test]
fn visibility_lists_only_for_a_planner_that_reads_them() {
    let unread = last_view(false);
    let read = last_view(true);
    // The run closed its bins either way, one bin behind at the last node.
    assert!(unread.bins >= 18, "{} bins", unread.bins);
    assert_eq!(unread.bins, read.bins);
    assert_eq!(unread.stage, read.stage);
    assert!(unread.low_visibility.is_empty() && unread.high_visibility.is_empty());
    // Read: every growth site of the bins so far is in one band or the middle one.
    assert!(!read.high_visibility.is_empty());
    assert!(read.high_visibility.windows(2).all(|w| w[0] < w[1]));
    assert!(read
        .low_visibility
        .iter()
        .all(|v| !read.high_visibility.contains(v)));
}
