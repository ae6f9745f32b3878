//! The hook a run's events go through, next to the events themselves (as tracing-core holds
//! `Subscriber` beside its events): planners call a [`Recorder`]; the MCAP writer (the
//! recorder crate) and the live analysis (the analyzer crate) both implement it, neither
//! knowing the other, and a [`Tee`] gives one run to both.
//!
//! Recording and feedback are two traits: a [`Recorder`] is told the events, and through its
//! [`Feedback`] a sink that analyzes them may answer the run (the stage, a stop, a view of the
//! analysis) — read by planners only through their context, never written.
//!
//! Planners are generic over [`Recorder`], so with [`NullRecorder`] every call and the building
//! of its event compile away ([`Recorder::emit`] takes a closure that is never run).

use crate::{Event, RunEnd, RunStart, Stage};

/// What a live analysis knew of the run as of a closed bin (the run reads it one bin behind, at
/// fixed nodes, so the same at the same node in every rerun): what a planner may adapt to.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LiveView {
    /// Bins closed.
    pub bins: u64,
    /// The learning stage of the current phase.
    pub stage: Option<Stage>,
    /// Nodes tried as growth sites whose visibility V_g is below 1/3 (the seed's low band,
    /// Figs 41/43), by id; empty unless the planner says it reads the analysis
    /// (`uses_live`), since building it walks every growth site at every bin.
    pub low_visibility: std::sync::Arc<[u64]>,
    /// Nodes tried as growth sites whose visibility V_g is at least 2/3 (the high band), by id
    /// in increasing order; empty unless the planner says it reads the analysis.
    pub high_visibility: std::sync::Arc<[u64]>,
    /// Coverage regions, when the analysis computes them.
    pub coverage_regions: Option<u64>,
    /// Closed bins since the coverage regions last grew in number.
    pub coverage_flat_bins: u64,
}

/// The kinds of event, for [`Recorder::enabled_for`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum EventKind {
    /// [`Event::Sample`].
    Sample,
    /// [`Event::Node`].
    Node,
    /// [`Event::Edge`].
    Edge,
    /// [`Event::Growth`].
    Growth,
    /// [`Event::Query`].
    Query,
    /// [`Event::Phase`].
    Phase,
    /// [`Event::EdgeChecked`].
    EdgeChecked,
    /// [`Event::NodeRemoved`].
    NodeRemoved,
}

impl EventKind {
    /// The kind of `event`.
    pub fn of(event: &Event) -> EventKind {
        match event {
            Event::Sample(_) => EventKind::Sample,
            Event::Node(_) => EventKind::Node,
            Event::Edge(_) => EventKind::Edge,
            Event::Growth(_) => EventKind::Growth,
            Event::Query(_) => EventKind::Query,
            Event::Phase(_) => EventKind::Phase,
            Event::EdgeChecked(_) => EventKind::EdgeChecked,
            Event::NodeRemoved(_) => EventKind::NodeRemoved,
        }
    }
}

/// What a sink that analyzes the events tells the run while it plans. Every answer defaults
/// to "nothing", so a sink that only keeps events implements it with an empty block.
pub trait Feedback {
    /// The learning stage the run (or its current phase) is in; `None` by default.
    fn stage(&self) -> Option<Stage> {
        None
    }

    /// Whether the run should stop because of what the sink found (`record --stop-at`: the
    /// stage asked for started); the run then ends with [`crate::StopReason::Stage`]. Never,
    /// by default.
    fn stop_requested(&self) -> bool {
        false
    }

    /// The crossing that asked for the stop: its stage and bin (see
    /// [`Feedback::stop_requested`]); `None` by default.
    fn stop_crossing(&self) -> Option<(Stage, u64)> {
        None
    }

    /// What the analysis knows as of the last closed bin; `None` by default.
    fn view(&self) -> Option<LiveView> {
        None
    }
}

/// Receives the events of a run. Only [`Recorder::record`] is required (and a [`Feedback`]
/// block, empty for a sink that answers nothing).
pub trait Recorder: Feedback {
    /// Whether events are wanted at all; `false` lets callers skip building them.
    #[inline(always)]
    fn enabled(&self) -> bool {
        true
    }

    /// Whether events of `kind` are wanted (by default: whether any are).
    #[inline(always)]
    fn enabled_for(&self, kind: EventKind) -> bool {
        let _ = kind;
        self.enabled()
    }

    /// The run starts with this `/run/start`, before any event.
    fn begin(&mut self, start: &RunStart) {
        let _ = start;
    }

    /// Takes one event.
    fn record(&mut self, event: Event);

    /// The run ended with these totals, after every event.
    fn end(&mut self, end: &RunEnd) {
        let _ = end;
    }

    /// Whether the recorder can no longer keep what it is given (its disk is full, its file
    /// gone): the run then stops at once rather than plan for nothing. Never, by default.
    fn failed(&self) -> bool {
        false
    }

    /// Builds and records an event of `kind` only when such events are wanted.
    #[inline(always)]
    fn emit(&mut self, kind: EventKind, build: impl FnOnce() -> Event)
    where
        Self: Sized,
    {
        if self.enabled_for(kind) {
            self.record(build());
        }
    }
}

/// Records nothing, at no cost.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullRecorder;

impl Feedback for NullRecorder {}

impl Recorder for NullRecorder {
    #[inline(always)]
    fn enabled(&self) -> bool {
        false
    }

    #[inline(always)]
    fn record(&mut self, _event: Event) {}
}

/// Two sinks given the same run: every event goes to the first, then to the second (each only
/// if it wants that kind); the run has failed when either has; the feedback is the first's
/// where it has any, else the second's.
#[derive(Debug, Default, Clone)]
pub struct Tee<A, B>(pub A, pub B);

impl<A: Feedback, B: Feedback> Feedback for Tee<A, B> {
    fn stage(&self) -> Option<Stage> {
        self.0.stage().or_else(|| self.1.stage())
    }

    fn stop_requested(&self) -> bool {
        self.0.stop_requested() || self.1.stop_requested()
    }

    fn stop_crossing(&self) -> Option<(Stage, u64)> {
        self.0.stop_crossing().or_else(|| self.1.stop_crossing())
    }

    fn view(&self) -> Option<LiveView> {
        self.0.view().or_else(|| self.1.view())
    }
}

impl<A: Recorder, B: Recorder> Recorder for Tee<A, B> {
    #[inline(always)]
    fn enabled(&self) -> bool {
        self.0.enabled() || self.1.enabled()
    }

    #[inline(always)]
    fn enabled_for(&self, kind: EventKind) -> bool {
        self.0.enabled_for(kind) || self.1.enabled_for(kind)
    }

    fn begin(&mut self, start: &RunStart) {
        self.0.begin(start);
        self.1.begin(start);
    }

    fn record(&mut self, event: Event) {
        let kind = EventKind::of(&event);
        match (self.0.enabled_for(kind), self.1.enabled_for(kind)) {
            (true, true) => {
                self.0.record(event.clone());
                self.1.record(event);
            }
            (true, false) => self.0.record(event),
            (false, true) => self.1.record(event),
            (false, false) => {}
        }
    }

    fn end(&mut self, end: &RunEnd) {
        self.0.end(end);
        self.1.end(end);
    }

    fn failed(&self) -> bool {
        self.0.failed() || self.1.failed()
    }
}

/// A pointer to a sink is that sink: `&mut R` and `Box<R>`.
macro_rules! forward {
    ($($ptr:ty),*) => {$(
        impl<R: Feedback + ?Sized> Feedback for $ptr {
            fn stage(&self) -> Option<Stage> {
                (**self).stage()
            }

            fn stop_requested(&self) -> bool {
                (**self).stop_requested()
            }

            fn stop_crossing(&self) -> Option<(Stage, u64)> {
                (**self).stop_crossing()
            }

            fn view(&self) -> Option<LiveView> {
                (**self).view()
            }
        }

        impl<R: Recorder + ?Sized> Recorder for $ptr {
            #[inline(always)]
            fn enabled(&self) -> bool {
                (**self).enabled()
            }

            #[inline(always)]
            fn enabled_for(&self, kind: EventKind) -> bool {
                (**self).enabled_for(kind)
            }

            fn begin(&mut self, start: &RunStart) {
                (**self).begin(start)
            }

            #[inline(always)]
            fn record(&mut self, event: Event) {
                (**self).record(event)
            }

            fn end(&mut self, end: &RunEnd) {
                (**self).end(end)
            }

            fn failed(&self) -> bool {
                (**self).failed()
            }
        }
    )*};
}

forward!(&mut R, Box<R>);

/// `None` answers nothing, like [`NullRecorder`]; `Some(r)` is `r`.
impl<R: Feedback> Feedback for Option<R> {
    fn stage(&self) -> Option<Stage> {
        self.as_ref().and_then(|r| r.stage())
    }

    fn stop_requested(&self) -> bool {
        self.as_ref().is_some_and(|r| r.stop_requested())
    }

    fn stop_crossing(&self) -> Option<(Stage, u64)> {
        self.as_ref().and_then(|r| r.stop_crossing())
    }

    fn view(&self) -> Option<LiveView> {
        self.as_ref().and_then(|r| r.view())
    }
}

/// `None` records nothing, like [`NullRecorder`]; `Some(r)` records into `r`.
impl<R: Recorder> Recorder for Option<R> {
    #[inline(always)]
    fn enabled(&self) -> bool {
        self.as_ref().is_some_and(|r| r.enabled())
    }

    #[inline(always)]
    fn enabled_for(&self, kind: EventKind) -> bool {
        self.as_ref().is_some_and(|r| r.enabled_for(kind))
    }

    fn begin(&mut self, start: &RunStart) {
        if let Some(r) = self {
            r.begin(start)
        }
    }

    #[inline(always)]
    fn record(&mut self, event: Event) {
        if let Some(r) = self {
            r.record(event)
        }
    }

    fn end(&mut self, end: &RunEnd) {
        if let Some(r) = self {
            r.end(end)
        }
    }

    fn failed(&self) -> bool {
        self.as_ref().is_some_and(|r| r.failed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NodeAdded, Sample};

    /// Keeps the kinds it wants.
    #[derive(Default)]
    struct Keep {
        only: Option<EventKind>,
        seen: Vec<EventKind>,
        stage: Option<Stage>,
    }

    impl Feedback for Keep {
        fn stage(&self) -> Option<Stage> {
            self.stage
        }
    }

    impl Recorder for Keep {
        fn enabled_for(&self, kind: EventKind) -> bool {
            self.only.is_none_or(|k| k == kind)
        }

        fn record(&mut self, event: Event) {
            self.seen.push(EventKind::of(&event));
        }
    }

    fn events() -> Vec<Event> {
        vec![
            Event::Sample(Sample {
                id: 0,
                iteration: 0,
                config: vec![0.0],
                valid: true,
                purpose: "uniform".into(),
                checks: 1,
            }),
            Event::Node(NodeAdded {
                node: 0,
                sample: Some(0),
                iteration: 0,
                config: vec![0.0],
                tree: None,
                parent: None,
            }),
        ]
    }

    #[test]
    fn tee_gives_each_sink_the_kinds_it_wants_and_the_first_feedback() {
        let mut tee = Tee(
            Keep {
                only: Some(EventKind::Node),
                ..Default::default()
            },
            Keep {
                stage: Some(Stage::ALL[1]),
                ..Default::default()
            },
        );
        for e in events() {
            tee.record(e);
        }
        assert_eq!(tee.0.seen, [EventKind::Node]);
        assert_eq!(tee.1.seen, [EventKind::Sample, EventKind::Node]);
        assert_eq!(tee.stage(), Some(Stage::ALL[1]));
        tee.0.stage = Some(Stage::ALL[2]);
        assert_eq!(tee.stage(), Some(Stage::ALL[2]));
        let none = Tee(NullRecorder, Option::<Keep>::None);
        assert!(!none.enabled());
        assert!(!none.stop_requested());
    }
}
