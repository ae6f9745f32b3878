//! The MCAP sink: options builder -> recorder -> explicit [`McapRecorder::finish`].
//!
//! The planner thread only stamps events (sequence, log time) and hands them over in batches; a
//! writer thread serialises them (`Event::write`: protobuf on the hot topics, JSON elsewhere)
//! and writes compressed chunks (`mcap_file`). A chunk is closed every `chunk_messages` messages
//! and, under the wall clock, at least once per `flush_interval`, so a killed process loses at
//! most the last chunk. Under the logical clock chunks are cut by
//! message count only, so the same run gives a byte-identical file.

use super::mcap_file::{Compression, McapFile};
use super::{Feedback, Recorder};
use crate::error::{Error, Result};
use planscope_schemas::{
    topics, Clock, Event, RunEnd, RunStart, MESSAGE_SCHEMAS, METADATA_NAME, PROFILE,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A file embedded in the log.
#[derive(Debug, Clone)]
pub struct Attachment {
    /// Attachment name, e.g. `problem/rigid-windows.toml`.
    pub name: String,
    /// Media type, e.g. `application/toml`.
    pub media_type: String,
    /// Contents.
    pub data: Vec<u8>,
}

/// Settings of an MCAP log; build one, then [`McapOptions::create`].
#[derive(Debug, Clone)]
pub struct McapOptions {
    clock: Clock,
    chunk_messages: usize,
    flush_interval: Duration,
    compression: Compression,
    batch: usize,
}

impl Default for McapOptions {
    fn default() -> Self {
        McapOptions {
            clock: Clock::Wall,
            chunk_messages: 4096,
            flush_interval: Duration::from_secs(1),
            compression: Compression::Lz4,
            batch: 512,
        }
    }
}

/// What [`McapRecorder::finish`] reports.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordSummary {
    /// Messages written, `/run/start` and `/run/end` included.
    pub messages: u64,
    /// Chunks written.
    pub chunks: u64,
    /// File size in bytes.
    pub bytes: u64,
    /// How long `finish` kept the caller waiting for the writer thread to drain its queue and
    /// close the file: the part of recording that does not overlap the planner.
    pub finish_wait: Duration,
}

impl McapOptions {
    /// Defaults: wall clock, chunks of 4096 messages, flushed at least every second, LZ4 chunks.
    pub fn new() -> Self {
        Self::default()
    }

    /// How `log_time` is stamped.
    pub fn clock(mut self, clock: Clock) -> Self {
        self.clock = clock;
        self
    }

    /// Messages per chunk (at least 1).
    pub fn chunk_messages(mut self, n: usize) -> Self {
        self.chunk_messages = n.max(1);
        self
    }

    /// Longest time a chunk stays open under the wall clock.
    pub fn flush_interval(mut self, d: Duration) -> Self {
        self.flush_interval = d;
        self
    }

    /// How chunks are compressed: LZ4 by default; zstd for smaller logs at about 1.1 times the
    /// recording's CPU; none (about 3.7 times the bytes) for measuring what compression costs.
    pub fn compression(mut self, compression: Compression) -> Self {
        self.compression = compression;
        self
    }

    /// How `log_time` will be stamped.
    pub fn clock_of(&self) -> Clock {
        self.clock
    }

    /// Creates the log at `path` and writes the header, schemas, channels, attachments, the
    /// `planscope` metadata record and the `/run/start` message.
    pub fn create(
        self,
        path: &Path,
        start: &RunStart,
        attachments: &[Attachment],
        metadata: BTreeMap<String, String>,
    ) -> Result<McapRecorder> {
        // Under an exclusive lock: a second run writing the same path is refused, not mixed in.
        let file =
            planscope_problems::files::create_locked(path).map_err(|e| Error::io(path, e))?;
        let io_err = |e: std::io::Error| Error::Log {
            path: path.to_path_buf(),
            source: Box::new(e),
        };
        let mut w = McapFile::new(
            BufWriter::new(file),
            PROFILE,
            concat!("planscope ", env!("CARGO_PKG_VERSION")),
            self.compression,
        )
        .map_err(io_err)?;
        let mut channels = BTreeMap::new();
        for s in MESSAGE_SCHEMAS {
            let sid = w
                .add_schema(s.name, s.encoding.schema_encoding(), s.schema_data())
                .map_err(io_err)?;
            let cid = w
                .add_channel(sid, s.topic, s.encoding.message_encoding())
                .map_err(io_err)?;
            channels.insert(s.topic, cid);
        }
        for a in attachments {
            w.attach(&a.name, &a.media_type, &a.data).map_err(io_err)?;
        }
        w.metadata(METADATA_NAME, &metadata).map_err(io_err)?;
        let data = serde_json::to_vec(start).map_err(|e| Error::Log {
            path: path.into(),
            source: Box::new(e),
        })?;
        w.message(channels[topics::RUN_START], 0, 0, &data);
        // On disk before planning starts: a run killed in its first second still reads as a
        // (truncated) planscope log.
        w.flush_chunk().map_err(io_err)?;
        let (tx, rx) = sync_channel::<Batch>(8);
        // Emptied batches travel back, so their memory is reused rather than freshly faulted in.
        let (free_tx, free_rx) = sync_channel::<Vec<Stamped>>(8);
        let batch = Arc::new(Mutex::new(Vec::with_capacity(self.batch)));
        let pending = batch.clone();
        let writer = WriterThread {
            w,
            channels,
            path: path.to_path_buf(),
            chunk_messages: self.chunk_messages,
            flush_interval: if self.clock == Clock::Wall {
                Some(self.flush_interval)
            } else {
                None
            },
            in_chunk: 1,
            messages: 1,
            chunks: 0,
        };
        let handle = std::thread::Builder::new()
            .name("planscope-mcap".into())
            .spawn(move || writer.run(rx, free_tx, pending))
            .map_err(|e| Error::io(path, e))?;
        Ok(McapRecorder {
            out: Out {
                tx: Some(tx),
                free: free_rx,
                batch_size: self.batch,
                last_send: Instant::now(),
                failed: false,
            },
            handle: Some(handle),
            batch,
            clock: self.clock,
            started: Instant::now(),
            flush_interval: self.flush_interval,
            sequence: 1,
            path: path.to_path_buf(),
            end_time: None,
        })
    }
}

/// A chunk holding this many bytes is closed whatever its message count.
const CHUNK_BYTES: usize = 8 << 20;

struct Stamped {
    sequence: u32,
    log_time: u64,
    event: Event,
}

enum Batch {
    Events(Vec<Stamped>),
    End(
        u32,
        u64,
        Box<RunEnd>,
        Vec<(String, BTreeMap<String, String>)>,
    ),
}

/// An open MCAP log. Dropping it without [`McapRecorder::finish`] leaves a log without summary
/// (readable up to its last chunk).
pub struct McapRecorder {
    out: Out,
    handle: Option<JoinHandle<Result<RecordSummary>>>,
    /// Events not yet handed over. Shared with the writer thread, which takes them itself when
    /// the planner has gone quiet for a flush interval (a planner stuck in one long call), so
    /// they reach the file even if the process is then killed. Batches are sent while this is
    /// held, so the writer, holding it, has every earlier batch in its channel already.
    batch: Arc<Mutex<Vec<Stamped>>>,
    clock: Clock,
    started: Instant,
    flush_interval: Duration,
    sequence: u32,
    path: PathBuf,
    /// `/run/end`'s time when [`McapRecorder::finish_at`] gives it.
    end_time: Option<u64>,
}

/// The planner side's end of the hand-over to the writer thread.
struct Out {
    tx: Option<SyncSender<Batch>>,
    free: Receiver<Vec<Stamped>>,
    batch_size: usize,
    last_send: Instant,
    failed: bool,
}

/// The batch, even if a thread panicked holding it (the events in it are still whole).
fn lock(m: &Mutex<Vec<Stamped>>) -> std::sync::MutexGuard<'_, Vec<Stamped>> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Hands `pending` (the batch, locked by the caller) to the writer while it is still locked.
fn hand_over(out: &mut Out, pending: &mut Vec<Stamped>) {
    if pending.is_empty() || out.failed {
        pending.clear();
        return;
    }
    // Written batches come back full: their events are dropped here, on the thread that
    // allocated them, so the allocator frees them locally and reuses the memory at once.
    let next = match out.free.try_recv() {
        Ok(mut v) => {
            v.clear();
            v
        }
        Err(_) => Vec::with_capacity(out.batch_size),
    };
    let batch = std::mem::replace(pending, next);
    if let Some(tx) = &out.tx {
        // A closed channel means the writer thread stopped on an error it reports at finish.
        if tx.send(Batch::Events(batch)).is_err() {
            out.failed = true;
        }
    }
    out.last_send = Instant::now();
}

impl McapRecorder {
    fn stamp(&mut self) -> (u32, u64) {
        let seq = self.sequence;
        self.sequence = self.sequence.wrapping_add(1);
        let t = match self.clock {
            Clock::Logical => seq as u64,
            Clock::Wall => self.started.elapsed().as_nanos() as u64,
        };
        (seq, t)
    }

    fn send(&mut self) {
        let mut pending = lock(&self.batch);
        hand_over(&mut self.out, &mut pending);
    }

    /// Records `event` at `log_time` (nanoseconds since the run started) instead of now: for a
    /// bridge that writes after the planner ran (the C ABI's OMPL recorder), so the log's
    /// timeline is the planner's. Times are taken as given; the caller keeps them in order.
    pub fn record_at(&mut self, event: Event, log_time: u64) {
        let sequence = self.sequence;
        self.sequence = self.sequence.wrapping_add(1);
        let mut pending = lock(&self.batch);
        pending.push(Stamped {
            sequence,
            log_time,
            event,
        });
        if pending.len() >= self.out.batch_size {
            hand_over(&mut self.out, &mut pending);
        }
    }

    /// [`McapRecorder::finish`] with `/run/end` at `log_time` (see [`McapRecorder::record_at`]).
    pub fn finish_at(mut self, end: RunEnd, log_time: u64) -> Result<RecordSummary> {
        self.end_time = Some(log_time);
        self.finish_with(end, Vec::new())
    }

    /// Writes `/run/end`, the summary and the footer, and reports the first error met while
    /// recording, if any.
    pub fn finish(self, end: RunEnd) -> Result<RecordSummary> {
        self.finish_with(end, Vec::new())
    }

    /// [`McapRecorder::finish`], with metadata records known only at the end (name, keys),
    /// written after `/run/end` (`record --stop-at`'s decision).
    pub fn finish_with(
        mut self,
        end: RunEnd,
        metadata: Vec<(String, BTreeMap<String, String>)>,
    ) -> Result<RecordSummary> {
        let began = Instant::now();
        self.send();
        let (seq, now) = self.stamp();
        let t = self.end_time.unwrap_or(now);
        if let Some(tx) = self.out.tx.take() {
            let _ = tx.send(Batch::End(seq, t, Box::new(end), metadata));
        }
        let handle = self.handle.take().ok_or_else(|| Error::Log {
            path: self.path.clone(),
            source: "already finished".into(),
        })?;
        let mut summary = handle.join().map_err(|_| Error::Log {
            path: self.path.clone(),
            source: "writer thread panicked".into(),
        })??;
        summary.finish_wait = began.elapsed();
        Ok(summary)
    }
}

/// Keeps events; answers nothing.
impl Feedback for McapRecorder {}

impl Recorder for McapRecorder {
    #[inline]
    fn enabled(&self) -> bool {
        true
    }

    fn record(&mut self, event: Event) {
        let (sequence, log_time) = self.stamp();
        let mut pending = lock(&self.batch);
        pending.push(Stamped {
            sequence,
            log_time,
            event,
        });
        let full = pending.len() >= self.out.batch_size;
        // Under the wall clock a quiet planner must still see its events reach the file.
        let stale = self.clock == Clock::Wall
            && pending.len().is_multiple_of(64)
            && self.out.last_send.elapsed() >= self.flush_interval / 4;
        if full || stale {
            hand_over(&mut self.out, &mut pending);
        }
    }

    fn failed(&self) -> bool {
        self.out.failed
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        // Without finish: hand over what is buffered and let the thread close the last chunk
        // without a summary, like a killed process but losing nothing buffered.
        self.send();
        self.out.tx.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

struct WriterThread {
    w: McapFile<BufWriter<File>>,
    channels: BTreeMap<&'static str, u16>,
    path: PathBuf,
    chunk_messages: usize,
    flush_interval: Option<Duration>,
    in_chunk: usize,
    messages: u64,
    chunks: u64,
}

impl WriterThread {
    fn err(&self, e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Error {
        Error::Log {
            path: self.path.clone(),
            source: e.into(),
        }
    }

    /// Writes a message on `topic` whose bytes (protobuf or JSON, the topic's encoding) `encode` appends.
    fn write(
        &mut self,
        topic: &str,
        sequence: u32,
        log_time: u64,
        encode: impl FnOnce(&mut Vec<u8>) -> serde_json::Result<()>,
    ) -> Result<()> {
        self.w
            .message_with(self.channels[topic], sequence, log_time, encode)
            .map_err(|e| self.err(e))?;
        self.messages += 1;
        self.in_chunk += 1;
        // The byte cut is a backstop for huge messages; like the count, it depends only on
        // content, so the logical clock's logs stay byte-reproducible.
        if self.in_chunk >= self.chunk_messages || self.w.chunk_len() >= CHUNK_BYTES {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if self.in_chunk > 0 {
            self.w.flush_chunk().map_err(|e| self.err(e))?;
            self.chunks += 1;
            self.in_chunk = 0;
        }
        Ok(())
    }

    /// Writes one batch; `Some` once the log is finished (`Batch::End`).
    fn handle(
        &mut self,
        batch: Batch,
        free: &SyncSender<Vec<Stamped>>,
    ) -> Result<Option<RecordSummary>> {
        match batch {
            Batch::Events(events) => {
                self.write_events(&events)?;
                // Back to the planner thread, events and all (see `hand_over`); a full return
                // channel (or a recorder gone) drops them here instead.
                let _ = free.try_send(events);
                Ok(None)
            }
            Batch::End(seq, t, end, metadata) => {
                self.write(topics::RUN_END, seq, t, |out| {
                    serde_json::to_writer(out, &*end)
                })?;
                self.flush()?;
                for (name, metadata) in metadata {
                    self.w.metadata(&name, &metadata).map_err(|e| self.err(e))?;
                }
                self.w.finish().map_err(|e| self.err(e))?;
                let bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
                Ok(Some(RecordSummary {
                    messages: self.messages,
                    chunks: self.chunks,
                    bytes,
                    finish_wait: Duration::ZERO,
                }))
            }
        }
    }

    fn write_events(&mut self, events: &[Stamped]) -> Result<()> {
        for s in events {
            self.write(s.event.topic(), s.sequence, s.log_time, |out| {
                s.event.write(out)
            })?;
        }
        Ok(())
    }

    /// A planner quiet for a whole flush interval may be stuck in one long call: the events it
    /// has not handed over yet are taken from the shared batch (every earlier batch is in the
    /// channel already, since batches are sent under its lock) and written, so a kill loses
    /// none of them. Skipped while the planner holds the batch.
    fn take_stalled(
        &mut self,
        rx: &Receiver<Batch>,
        pending: &Mutex<Vec<Stamped>>,
        free: &SyncSender<Vec<Stamped>>,
    ) -> Result<Option<RecordSummary>> {
        let Ok(mut waiting) = pending.try_lock() else {
            return Ok(None);
        };
        while let Ok(b) = rx.try_recv() {
            if let Some(done) = self.handle(b, free)? {
                return Ok(Some(done));
            }
        }
        if !waiting.is_empty() {
            let events = std::mem::take(&mut *waiting);
            drop(waiting);
            self.write_events(&events)?;
        }
        Ok(None)
    }

    fn run(
        mut self,
        rx: Receiver<Batch>,
        free: SyncSender<Vec<Stamped>>,
        pending: Arc<Mutex<Vec<Stamped>>>,
    ) -> Result<RecordSummary> {
        let mut last_flush = Instant::now();
        loop {
            let next = match self.flush_interval {
                Some(iv) => match rx.recv_timeout(iv) {
                    Ok(b) => Some(b),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => {
                        // Dropped without finish: close the open chunk, write no summary.
                        self.flush()?;
                        return Err(self.err("log closed without finish"));
                    }
                },
                None => match rx.recv() {
                    Ok(b) => Some(b),
                    Err(_) => {
                        self.flush()?;
                        return Err(self.err("log closed without finish"));
                    }
                },
            };
            let done = match next {
                Some(b) => self.handle(b, &free)?,
                // Only under the wall clock (the logical clock's logs stay byte-reproducible).
                None => self.take_stalled(&rx, &pending, &free)?,
            };
            if let Some(summary) = done {
                return Ok(summary);
            }
            if let Some(iv) = self.flush_interval {
                if last_flush.elapsed() >= iv {
                    self.flush()?;
                    last_flush = Instant::now();
                }
            }
        }
    }
}
