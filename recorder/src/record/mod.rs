//! The recording hook planners call, and its implementations.
//!
//! Planners are generic over [`Recorder`], so with [`NullRecorder`] every call and the building
//! of its event compile away ([`Recorder::emit`] takes a closure that is never run).
//! Recording errors never reach the planner loop: sinks keep the first error and report it from
//! their `finish`.

mod mcap_sink;

pub use mcap_sink::{Attachment, McapOptions, McapRecorder, RecordSummary};

use planscope_schemas::Event;

/// Receives the events of a run.
pub trait Recorder {
    /// Whether events are wanted at all; `false` lets callers skip building them.
    fn enabled(&self) -> bool;

    /// Takes one event.
    fn record(&mut self, event: Event);

    /// Builds and records an event only when recording is enabled.
    #[inline(always)]
    fn emit(&mut self, build: impl FnOnce() -> Event)
    where
        Self: Sized,
    {
        if self.enabled() {
            self.record(build());
        }
    }
}

/// Records nothing, at no cost.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    #[inline(always)]
    fn enabled(&self) -> bool {
        false
    }

    #[inline(always)]
    fn record(&mut self, _event: Event) {}
}

/// Keeps every event in memory, for tests.
#[derive(Debug, Default, Clone)]
pub struct MemoryRecorder {
    /// Events in the order they were recorded.
    pub events: Vec<Event>,
}

impl Recorder for MemoryRecorder {
    fn enabled(&self) -> bool {
        true
    }

    fn record(&mut self, event: Event) {
        self.events.push(event);
    }
}

impl<R: Recorder> Recorder for &mut R {
    #[inline(always)]
    fn enabled(&self) -> bool {
        (**self).enabled()
    }

    #[inline(always)]
    fn record(&mut self, event: Event) {
        (**self).record(event)
    }
}
