//! The analysis while planning: a sink that feeds every event to the analyzer's own folds
//! (the same [`Replay`] `analyze` runs on a log, with the replay's bin rule), knows the learning
//! stage as bins close, and asks the run to stop when the stage given to `record --stop-at`
//! starts (the seed's IMG use of the metrics, VIII.B.2). It records nothing itself: a run
//! gives its events to the log and to it together through a [`Tee`](planscope_schemas::sink::Tee).

use crate::config::{Config, StageRule};
use crate::error::{Error, Result};
use crate::metrics::offline::Offline;
use crate::metrics::rate_of_change::{first_fall, stage};
use crate::stream::{bin_of, closes_bin, Replay, Setup};
use planscope_schemas::sink::{Feedback, LiveView, Recorder};
use planscope_schemas::{Event, RunStart, Stage};
use std::collections::BTreeMap;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

/// How to analyze a run live: the analysis configuration (`analyze`'s keys) and the stage to
/// stop at (an index into [`Stage::ALL`]), if any.
#[derive(Debug, Clone, Default)]
pub struct LiveOptions {
    /// The analysis configuration; resolved per run (`Config::for_run`).
    pub config: Config,
    /// Stop when this stage starts.
    pub stop_at: Option<usize>,
}

/// What the live analysis decided.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// The stage asked for.
    pub stage: Stage,
    /// Its threshold.
    pub threshold: f64,
    /// The bin its crossing was found at (`analyze` reports the same bin).
    pub bin: u64,
    /// Nodes at the end of that bin, where the rule fired (as `analyze`'s `stages[k].nodes`).
    pub nodes: u64,
    /// Nodes when the decision was taken (the node that closed the bin).
    pub nodes_at_decision: u64,
}

impl Decision {
    /// The `planscope.stop-at` metadata record's keys: stage, threshold, rule, bin, nodes, and
    /// the analysis configuration used (JSON).
    pub fn metadata(&self, config: &Config) -> BTreeMap<String, String> {
        BTreeMap::from([
            ("stage".into(), self.stage.name().into()),
            ("threshold".into(), self.threshold.to_string()),
            ("rule".into(), "first-fall".into()),
            ("bin".into(), self.bin.to_string()),
            ("nodes".into(), self.nodes.to_string()),
            (
                "nodes_at_decision".into(),
                self.nodes_at_decision.to_string(),
            ),
            (
                "config".into(),
                serde_json::to_string(config).unwrap_or_default(),
            ),
        ])
    }
}

/// What the analysis knew when it closed a bin (or took a phase's start): handed to the
/// planner thread, which answers from the last one it took.
#[derive(Debug, Clone, Default)]
struct Snapshot {
    /// The current stage (none before the first bin closed).
    stage: Option<Stage>,
    /// The crossing asked for fired: the run (or phase) should stop.
    stop: bool,
    /// The crossing that raised `stop` (a switch or the stop), as the next phase's event
    /// records it.
    crossing: Option<(Stage, u64)>,
    /// `--stop-at`'s decision, once taken.
    decision: Option<Decision>,
    view: LiveView,
}

/// Why the analysis thread stopped early, left for the end.
type Broken = Arc<Mutex<Option<String>>>;

/// Events handed to the analysis thread at a time.
const BATCH: usize = 256;

/// A sink that analyzes what the run records: events go in batches to the folds on a thread of
/// their own (as the MCAP writer has), so the planner's thread only hands them over.
///
/// When something reads the analysis while planning (`--stop-at`, `--switch-at`, a planner
/// that adapts to it), the run reads it one bin behind: at the node that closes bin `b` the
/// planner's thread takes what the folds knew when they closed bin `b - 1` (waiting, blocked, in
/// the rare case they have not closed it yet), so the folds close a bin while the planner plans
/// the next, and the stage it reads and the stop it is asked for are the same at the same node
/// in every rerun (same seed, same run). A phase's start is read at once: the planner waits
/// there until the folds have taken it. Otherwise (`record --live` alone) it never waits.
pub struct LiveAnalysis {
    tx: Option<SyncSender<(Vec<Event>, bool)>>,
    ack: Receiver<Snapshot>,
    /// Snapshots asked for and not yet taken.
    pending: usize,
    /// The last snapshot taken: what [`Feedback`] answers from.
    seen: Snapshot,
    /// `/nodes` events recorded.
    nodes: u64,
    batch: Vec<Event>,
    bin_size: u64,
    broken: Broken,
    handle: Option<JoinHandle<()>>,
    /// `/run/phase` events recorded.
    phases: usize,
    /// Whether the planner waits for the folds at each bin's end.
    sync: bool,
    /// The configuration the folds run under.
    config: Config,
}

/// The analysis thread's state: the same [`Replay`] `analyze` runs.
struct Analysis {
    replay: Replay,
    window: usize,
    thresholds: [f64; 3],
    stop_at: Option<usize>,
    /// `RunStart.switch`: the switch stage's index and the number of phases.
    switch: Option<(usize, usize)>,
    phase: usize,
    /// The bin the current phase's first node fell in: its crossings are over bins from here.
    phase_bin: usize,
    bin_size: u64,
    coverage: Option<u64>,
    coverage_flat_bins: u64,
    seen_bins: usize,
    sequence: u32,
    started: Instant,
    nodes: u64,
    state: Snapshot,
    /// A planner reads the view: its visibility lists are built at every bin (a pass over
    /// every growth site, so a run that no planner reads skips them).
    read_live: bool,
}

impl Analysis {
    fn push(&mut self, event: &Event) -> std::result::Result<(), String> {
        if matches!(event, Event::Node(_)) {
            self.nodes += 1;
        }
        let t = self.started.elapsed().as_nanos() as u64;
        self.replay
            .push(self.sequence, t, event)
            .map_err(|e| e.to_string())?;
        self.sequence += 1;
        if let Event::Phase(p) = event {
            // The planner waits on this event: the next phase starts with no stop asked for.
            self.phase = p.phase as usize;
            self.phase_bin = bin_of(self.nodes, self.bin_size) as usize;
            self.state.stage = Some(Stage::ALL[0]);
            self.state.stop = false;
        }
        if self.replay.bins().len() > self.seen_bins {
            self.bins_closed();
        }
        Ok(())
    }

    /// The stage whose start ends the current phase: the switch stage before the last phase,
    /// `--stop-at`'s in it.
    fn target(&self) -> (Option<usize>, bool) {
        match self.switch {
            Some((k, n)) if self.phase + 1 < n => (Some(k), false),
            _ => (self.stop_at, true),
        }
    }

    /// New bins closed: the crossings by the first-fall rule over the current phase's bins,
    /// computed by the analyzer's own function on the rates its folds wrote.
    fn bins_closed(&mut self) {
        let bins = self.replay.bins();
        self.seen_bins = bins.len();
        let from = self.phase_bin.min(bins.len());
        let a: Vec<f64> = bins[from..].iter().map(|b| b.delta_max_diameter).collect();
        let b: Vec<f64> = bins[from..].iter().map(|b| b.delta_sum_diameter).collect();
        let crossings =
            first_fall(&a, &b, self.window, &self.thresholds).map(|c| c.map(|i| i + from));
        let now = stage(self.seen_bins - 1, &crossings);
        self.state.stage = Some(now);
        let coverage = bins.last().and_then(|b| b.coverage).map(|c| c.0);
        if coverage > self.coverage {
            self.coverage = coverage;
            self.coverage_flat_bins = 0;
        } else {
            self.coverage_flat_bins += 1;
        }
        let vis = &self.replay.model().visibility;
        let (low, high) = if self.read_live {
            (vis.low().into(), vis.high().into())
        } else {
            (Arc::from([]), Arc::from([]))
        };
        let view = LiveView {
            bins: self.seen_bins as u64,
            stage: Some(now),
            low_visibility: low,
            high_visibility: high,
            coverage_regions: self.coverage,
            coverage_flat_bins: self.coverage_flat_bins,
        };
        self.state.view = view;
        let (Some(k), stops) = self.target() else {
            return;
        };
        if self.state.stop {
            return;
        }
        let Some(at) = crossings[k] else { return };
        self.state.crossing = Some((Stage::ALL[k], at as u64));
        if stops {
            let nodes = bins.get(at).map_or(0, |b| b.nodes);
            self.state.decision = Some(Decision {
                stage: Stage::ALL[k],
                threshold: self.thresholds[k],
                bin: at as u64,
                nodes,
                // The planner's thread sets it when it takes this (one bin later).
                nodes_at_decision: 0,
            });
        }
        self.state.stop = true;
    }
}

impl LiveAnalysis {
    /// Refuses what the live analysis cannot do, before anything is recorded.
    pub fn check(config: &Config, stop_at: Option<usize>) -> Result<()> {
        if stop_at.is_some() && config.stages.rule != StageRule::FirstFall {
            return Err(Error::Config(
                "--stop-at needs stages.rule = first-fall: stay-below looks at bins after the crossing, which a running planner does not have".into(),
            ));
        }
        Ok(())
    }

    /// Analyzes under `config` (resolved for this run) the run that `start` begins; `offline`
    /// gives the offline tests for p > 0 ([`Offline::for_run`]). `stop_at`: a [`Stage::ALL`]
    /// index. `read_live`: the planner reads the analysis while it plans (it then waits for
    /// every bin's folds, as `stop_at` and a switching run do); without it the folds leave the
    /// regions out, since the stage does not depend on them, and the view's visibility lists
    /// stay empty (no planner reads them).
    pub fn new(
        start: &RunStart,
        offline: Option<Offline>,
        config: &Config,
        stop_at: Option<usize>,
        read_live: bool,
    ) -> Result<LiveAnalysis> {
        Self::check(config, stop_at)?;
        let sync = read_live || stop_at.is_some() || start.switch.is_some();
        let broken = Broken::default();
        let (tx, rx) = sync_channel::<(Vec<Event>, bool)>(16);
        let (ack_tx, ack) = sync_channel::<Snapshot>(2);
        let bin_size = config.bin_size;
        let mut config = config.clone();
        if !read_live {
            // A stage depends only on the diameters' rates; what else the folds compute reaches
            // the run only through the view, which only an adapting planner reads. Without one
            // the regions, the largest fold beside the diameters, are left out.
            config.regions.enabled = false;
        }
        let ours = config.clone();
        let start = start.clone();
        let theirs = broken.clone();
        let handle = std::thread::Builder::new()
            .name("planscope-live".into())
            .spawn(move || {
                let replay = Replay::new(Setup {
                    start: &start,
                    config: &config,
                    goal: start
                        .goal_region
                        .as_ref()
                        .map(|g| (g.center.clone(), g.radius)),
                    offline,
                    region_rows: false,
                    // Stages and the view read no node class: the classifier (and its offline
                    // tests at p > 0) would be a fifth of the live folds' work for nothing.
                    classes: false,
                });
                let mut a = Analysis {
                    replay,
                    window: config.global.window,
                    thresholds: config.stages.thresholds,
                    stop_at,
                    switch: start
                        .switch
                        .as_ref()
                        .and_then(|s| Some((Stage::from_name(&s.at)?.index(), s.phases.len()))),
                    phase: 0,
                    phase_bin: 0,
                    bin_size: config.bin_size,
                    coverage: None,
                    coverage_flat_bins: 0,
                    read_live,
                    seen_bins: 0,
                    sequence: 1,
                    started: Instant::now(),
                    nodes: 0,
                    state: Snapshot::default(),
                };
                let mut ok = true;
                for (events, sync) in rx {
                    for e in &events {
                        if !ok {
                            break;
                        }
                        if let Err(why) = a.push(e) {
                            if let Ok(mut b) = theirs.lock() {
                                *b = Some(why);
                            }
                            // The log goes on; the analysis stops at the first bad event.
                            ok = false;
                        }
                    }
                    if sync && ack_tx.send(a.state.clone()).is_err() {
                        return;
                    }
                }
            })
            .map_err(|e| Error::Config(format!("cannot start the live analysis thread: {e}")))?;
        Ok(LiveAnalysis {
            tx: Some(tx),
            ack,
            pending: 0,
            seen: Snapshot::default(),
            nodes: 0,
            batch: Vec::with_capacity(BATCH),
            bin_size,
            broken,
            handle: Some(handle),
            phases: 0,
            sync,
            config: ours,
        })
    }

    /// The configuration the folds run under: the one given, without the regions when nothing
    /// reads the view (see [`LiveAnalysis::new`]).
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// `/run/phase` events seen: the phases that started.
    pub fn phases(&self) -> usize {
        self.phases
    }

    /// Hands the rest to the analysis, waits for it, and returns the decision (if one was
    /// taken) and the first event the folds refused (a planner that breaks the stream's
    /// invariants), if any.
    pub fn finish(mut self) -> (Option<Decision>, Option<String>) {
        self.send(false);
        self.tx.take();
        // Snapshots the run no longer reads: taken and dropped, so the thread never waits on
        // them.
        while self.pending > 0 && self.ack.recv().is_ok() {
            self.pending -= 1;
        }
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        // Only a decision the run took: one the folds reached after the planner's last bin
        // never stopped it.
        let decision = self.seen.decision.clone();
        let broken = self.broken.lock().ok().and_then(|b| b.clone());
        (decision, broken)
    }

    /// Hands the batch over; with `sync`, asks for the snapshot the folds take after it.
    fn send(&mut self, sync: bool) {
        if self.batch.is_empty() && !sync {
            return;
        }
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        if let Some(tx) = &self.tx {
            // A gone analysis thread just drops them; then there is no answer to wait for.
            if tx.send((batch, sync)).is_ok() && sync {
                self.pending += 1;
            }
        }
    }

    /// Takes snapshots, in order, until at most `left` are still to come.
    fn take_until(&mut self, left: usize) {
        while self.pending > left {
            let Ok(next) = self.ack.recv() else {
                // The analysis thread is gone: nothing more will come.
                self.pending = 0;
                return;
            };
            self.pending -= 1;
            let was_decided = self.seen.decision.is_some();
            self.seen = next;
            if !was_decided {
                if let Some(d) = &mut self.seen.decision {
                    d.nodes_at_decision = self.nodes;
                }
            }
        }
    }
}

impl Recorder for LiveAnalysis {
    fn record(&mut self, event: Event) {
        // The replay's own rule: the node after a bin's last closes that bin.
        // So does a phase's start: the analysis resets the stop before the phase plans.
        let (closes, phase) = match &event {
            Event::Node(n) => {
                self.nodes += 1;
                (closes_bin(n.node, self.bin_size), false)
            }
            Event::Phase(_) => {
                self.phases += 1;
                (true, true)
            }
            _ => (false, false),
        };
        self.batch.push(event);
        if closes || self.batch.len() >= BATCH {
            self.send(closes && self.sync);
        }
        if closes && self.sync {
            // A bin's end: what the folds knew a bin ago. A phase's start: what they know now.
            self.take_until(if phase { 0 } else { 1 });
        }
    }
}

impl Feedback for LiveAnalysis {
    fn stage(&self) -> Option<Stage> {
        self.seen.stage
    }

    fn stop_requested(&self) -> bool {
        self.seen.stop
    }

    fn stop_crossing(&self) -> Option<(Stage, u64)> {
        self.seen.crossing
    }

    fn view(&self) -> Option<LiveView> {
        Some(self.seen.view.clone())
    }
}

impl Drop for LiveAnalysis {
    /// A run that ends without [`LiveAnalysis::finish`] (an error) still stops the thread.
    fn drop(&mut self) {
        self.tx.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}
