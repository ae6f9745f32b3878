//! A streaming reader of planscope logs, in sequence order, with memory bounded by the chunk
//! size: records are pulled from the file through mcap's sans-io linear reader, one chunk
//! decompressed at a time (whole chunks only: a chunk is CRC-checked before any of its messages
//! is yielded). A log that ends without its footer (a killed recorder) is read up to its last
//! complete chunk and marked truncated; if the end of the file cuts a chunk, that chunk's whole
//! records are read after it (as the mcap crate's own reader does), and counted in
//! [`LogReader::salvaged`].
//!
//! Hostile bytes: before anything is read, [`layout::scan`] walks the top-level records to find
//! where the data section really ends (an unfinished chunk or a cut record ends it), and the
//! linear reader is fed only that far, so a record whose length runs past the file is never
//! waited for or allocated. Every record, and every chunk's decompressed content, is limited to
//! [`MAX_RECORD`] bytes; the summary section is never parsed. Only regular files are read.

use crate::error::{Error, Result};
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use planscope_schemas::{major_version, topics, Encoding, Event, RunEnd, RunStart, SCHEMA_MAJOR};
pub mod layout;
mod records;
pub mod validate;

/// The largest `/run/start` a reader decodes: bounds, weights and names of 4096 coordinates and
/// the planner's parameters take well under a tenth of it.
pub const MAX_START_BYTES: usize = 4 << 20;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest record (chunk, attachment, decompressed chunk content) the reader accepts: a
/// bound on its memory per log (about twice this at most: a chunk's compressed and
/// decompressed bytes). planscope's recorder cuts chunks at 8 MiB of content.
pub const MAX_RECORD: usize = 256 << 20;

/// An attachment of the log.
#[derive(Debug, Clone)]
pub struct LogAttachment {
    /// Name, e.g. `problem/rigid-windows.toml`.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Contents.
    pub data: Vec<u8>,
}

/// One message after `/run/start`.
#[derive(Debug, Clone)]
pub enum Item {
    /// An event with its MCAP sequence and log time.
    Event {
        /// MCAP sequence.
        sequence: u32,
        /// MCAP log time.
        log_time: u64,
        /// The event.
        event: Event,
    },
    /// `/run/end`.
    End(RunEnd),
}

/// What a log can be read from: a file, or bytes in memory (`std::io::Cursor`).
pub trait ByteSource: std::io::Read + std::io::Seek + Send {}

impl<T: std::io::Read + std::io::Seek + Send> ByteSource for T {}

/// An open log: its `/run/start`, what came before it, and a stream of the rest.
pub struct LogReader {
    path: PathBuf,
    file: Box<dyn ByteSource>,
    reader: LinearReader,
    /// Each channel's topic and message encoding, by channel id (a table, not a map: two
    /// lookups a message; ids are 16 bits, so it is bounded).
    channels: Vec<Option<Channel>>,
    /// The last message's bytes (one buffer for the whole read: a message copied out of its
    /// chunk costs no allocation unless its decoding is left to another thread).
    data: Vec<u8>,
    /// The run's first message.
    pub start: RunStart,
    /// Attachments met so far (all of them, since the recorder writes them first).
    pub attachments: Vec<LogAttachment>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Messages counted on channels since registered again (under their old topic), and on
    /// ids with no channel (topic `?`); [`LogReader::counts`] adds the channels' own.
    other_counts: BTreeMap<String, u64>,
    last_sequence: u32,
    at_eof: bool,
    finished: bool,
    /// The file ended before its footer; set once the stream has been drained.
    pub truncated: bool,
    /// `/run/end` was read.
    pub saw_end: bool,
    /// Bytes of the file read so far (for progress bars).
    pub bytes_read: u64,
    /// Size of the file.
    pub file_len: u64,
    /// Bytes of the file the linear read may use ([`layout::Layout::readable`]).
    readable: u64,
    /// The data section ends with its `DataEnd` record.
    complete: bool,
    /// Things odd about the file that did not stop the read (trailing data, a damaged
    /// summary section), for the caller to show.
    pub warnings: Vec<String>,
    /// A chunk the end of the file cuts ([`layout::Layout::cut_chunk`]), still to be read.
    cut_chunk: Option<u64>,
    /// Messages read from that chunk's whole records (its CRC covers all of its data, so they
    /// are not checked by it).
    pub salvaged: u64,
    salvaging: bool,
}

/// What the reader keeps of a channel record.
struct Channel {
    topic: String,
    /// The contract's name for the topic, when it is one of the contract's.
    known: Option<&'static str>,
    /// The message encoding (its name when planscope does not read it).
    encoding: Result<Encoding, String>,
    /// Messages read on it so far.
    count: u64,
}

/// An error in the log at `path`.
fn log_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Log {
        path: path.into(),
        message: message.into(),
    }
}

/// A message read, decoded or not yet ([`LogReader::next_message`]).
pub(crate) enum Message {
    Decoded(Item),
    Raw(RawEvent),
}

/// An event message still to be decoded.
pub(crate) struct RawEvent {
    sequence: u32,
    log_time: u64,
    topic: &'static str,
    encoding: Encoding,
    data: Vec<u8>,
}

impl RawEvent {
    fn decode(self, path: &Path) -> Result<Item> {
        let RawEvent {
            sequence,
            log_time,
            topic,
            encoding,
            data,
        } = self;
        decode_event(path, sequence, log_time, topic, encoding, &data)
    }
}

/// Decodes message `sequence` on `topic`.
fn decode_event(
    path: &Path,
    sequence: u32,
    log_time: u64,
    topic: &str,
    encoding: Encoding,
    data: &[u8],
) -> Result<Item> {
    let err = |message: String| log_error(path, message);
    match Event::decode(topic, encoding, data) {
        Some(Ok(event)) => Ok(Item::Event {
            sequence,
            log_time,
            event,
        }),
        Some(Err(e)) => Err(err(format!(
            "message {sequence} on {topic} does not parse: {e}"
        ))),
        None => Err(err(format!(
            "message {sequence} on unknown topic '{topic}'"
        ))),
    }
}

impl Message {
    /// The item, decoding it if the reader did not.
    pub(crate) fn decode(self, path: &Path) -> Result<Item> {
        match self {
            Message::Decoded(item) => Ok(item),
            Message::Raw(raw) => raw.decode(path),
        }
    }
}

/// A record read: a message (its bytes in [`LogReader`]'s buffer) or the end.
enum Raw {
    Message {
        channel: u16,
        sequence: u32,
        log_time: u64,
    },
    Done,
}

impl LogReader {
    /// Opens `path` and reads up to and including `/run/start`.
    pub fn open(path: &Path) -> Result<LogReader> {
        let io_err = |e| Error::Io {
            path: path.into(),
            source: e,
        };
        // Checked before opening: opening a FIFO for reading blocks until a writer comes.
        let meta = std::fs::metadata(path).map_err(io_err)?;
        if !meta.is_file() {
            return Err(log_error(
                path,
                "not a regular file (a directory, FIFO or device); planscope reads logs from files",
            ));
        }
        let file = File::open(path).map_err(io_err)?;
        Self::from_reader(path, file)
    }

    /// Reads a log from any seekable byte source (bytes in memory: `std::io::Cursor`), up to
    /// and including `/run/start`; `name` stands for it in messages.
    pub fn from_reader(name: &Path, source: impl ByteSource + 'static) -> Result<LogReader> {
        let path = name;
        let io_err = |e| Error::Io {
            path: path.into(),
            source: e,
        };
        let mut file: Box<dyn ByteSource> = Box::new(source);
        use std::io::Seek as _;
        let file_len = file.seek(std::io::SeekFrom::End(0)).map_err(io_err)?;
        let Some(layout) = layout::scan(&mut file, file_len).map_err(io_err)? else {
            return Err(log_error(
                path,
                "not an MCAP file (it does not start with the MCAP magic)",
            ));
        };
        file.rewind().map_err(io_err)?;
        let opts = LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(MAX_RECORD);
        let mut r = LogReader {
            path: path.into(),
            file,
            reader: LinearReader::new_with_options(opts),
            channels: Vec::new(),
            data: Vec::new(),
            start: placeholder_start(),
            attachments: Vec::new(),
            metadata: BTreeMap::new(),
            other_counts: BTreeMap::new(),
            last_sequence: 0,
            at_eof: false,
            finished: false,
            truncated: false,
            saw_end: false,
            bytes_read: 0,
            file_len,
            readable: layout.readable,
            complete: layout.complete,
            warnings: layout.warnings,
            cut_chunk: layout.cut_chunk,
            salvaged: 0,
            salvaging: false,
        };
        let first = match r.next_raw() {
            Ok(x) => x,
            Err(e) if r.channels.iter().all(Option::is_none) => {
                return Err(r.err(format!("not a readable MCAP file ({e})")))
            }
            Err(e) => return Err(e),
        };
        match first {
            Raw::Message { channel, .. } if r.topic(channel) == topics::RUN_START => {
                let data = std::mem::take(&mut r.data);
                if data.len() > MAX_START_BYTES {
                    return Err(r.err(format!(
                        "/run/start is {} bytes, over the {MAX_START_BYTES} a run's description may have",
                        data.len()
                    )));
                }
                let v: serde_json::Value = serde_json::from_slice(&data)
                    .map_err(|e| r.err(format!("/run/start is not JSON: {e}")))?;
                let version = v
                    .get("schema_version")
                    .and_then(|s| s.as_str())
                    .unwrap_or("");
                match major_version(version) {
                    Some(m) if m > SCHEMA_MAJOR => {
                        return Err(r.err(format!(
                            "written with log schema {version}, newer than this planscope reads (major {SCHEMA_MAJOR}); upgrade planscope"
                        )))
                    }
                    None => return Err(r.err(format!("/run/start has no valid schema_version ('{version}')"))),
                    _ => {}
                }
                r.start = serde_json::from_value(v)
                    .map_err(|e| r.err(format!("/run/start does not parse: {e}")))?;
                validate::run_start(&r.start).map_err(|m| r.err(m))?;
                if let Some(a) = r
                    .attachments
                    .iter()
                    .find(|a| a.name == r.start.problem.attachment)
                {
                    validate::problem_attachment(&r.start, &a.data).map_err(|m| r.err(m))?;
                }
                r.count(channel);
                Ok(r)
            }
            Raw::Message { channel, .. } => {
                let t = r.topic(channel).to_string();
                Err(r.err(format!(
                    "first message is on '{t}', not /run/start: not a planscope log"
                )))
            }
            Raw::Done if r.truncated => {
                Err(r.err("the file ends before its /run/start is whole (cut as the recorder started, or a record length is damaged): nothing to analyze"))
            }
            Raw::Done => Err(r.err("no /run/start message: empty or not a planscope log")),
        }
    }

    fn err(&self, m: impl Into<String>) -> Error {
        log_error(&self.path, m)
    }

    fn channel(&self, channel: u16) -> Option<&Channel> {
        self.channels.get(channel as usize)?.as_ref()
    }

    fn topic(&self, channel: u16) -> &str {
        self.channel(channel).map_or("?", |c| c.topic.as_str())
    }

    fn count(&mut self, channel: u16) {
        match self.channels.get_mut(channel as usize) {
            Some(Some(c)) => c.count += 1,
            _ => *self.other_counts.entry("?".into()).or_default() += 1,
        }
    }

    /// Messages per topic read so far (`/run/start` included).
    pub fn counts(&self) -> BTreeMap<String, u64> {
        let mut counts = self.other_counts.clone();
        for c in self.channels.iter().flatten().filter(|c| c.count > 0) {
            *counts.entry(c.topic.clone()).or_default() += c.count;
        }
        counts
    }

    /// The file path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn next_raw(&mut self) -> Result<Raw> {
        loop {
            if self.finished {
                return Ok(Raw::Done);
            }
            let event = match self.reader.next_event() {
                None => {
                    self.truncated |= !self.complete;
                    self.finished = !self.salvage()?;
                    continue;
                }
                Some(Err(e)) => {
                    // In the cut chunk, an error only ends what can be read of it: the file is
                    // already known to be cut, and every record yielded from it was whole.
                    if self.at_eof || self.salvaging {
                        self.truncated = true;
                        self.finished = !self.salvage()?;
                        continue;
                    }
                    return Err(self.err(format!("corrupt MCAP data: {e}")));
                }
                Some(Ok(ev)) => ev,
            };
            match event {
                LinearReadEvent::ReadRequest(n) => {
                    let left = self.readable.saturating_sub(self.bytes_read);
                    let n = n.min(usize::try_from(left).unwrap_or(usize::MAX));
                    let buf = self.reader.insert(n);
                    let got = self.file.read(buf).map_err(|e| Error::Io {
                        path: self.path.clone(),
                        source: e,
                    })?;
                    if got == 0 {
                        self.at_eof = true;
                    }
                    self.bytes_read += got as u64;
                    self.reader.notify_read(got);
                }
                LinearReadEvent::Record { opcode, data } => {
                    use records::{ATTACHMENT, CHANNEL, MESSAGE, METADATA};
                    if opcode == mcap::records::op::DATA_END {
                        self.finished = true;
                        continue;
                    }
                    // Only the records the reader uses are parsed, each after its inner
                    // lengths are checked (see `records`).
                    if ![CHANNEL, MESSAGE, ATTACHMENT, METADATA].contains(&opcode) {
                        continue;
                    }
                    if !records::lengths_fit(opcode, data) {
                        return Err(self.err(format!(
                            "corrupt MCAP record (opcode {opcode:#04x}): a length inside it runs past its end"
                        )));
                    }
                    let rec = mcap::parse_record(opcode, data).map_err(|e| Error::Log {
                        path: self.path.clone(),
                        message: format!("corrupt MCAP record: {e}"),
                    })?;
                    match rec {
                        Record::Channel(c) => {
                            let encoding = Encoding::parse(&c.message_encoding)
                                .ok_or_else(|| c.message_encoding.clone());
                            let known = planscope_schemas::schema_for(&c.topic).map(|s| s.topic);
                            let id = c.id as usize;
                            if self.channels.len() <= id {
                                self.channels.resize_with(id + 1, || None);
                            }
                            // A channel id registered again (perhaps under another topic):
                            // what it counted so far stays its old topic's.
                            if let Some(old) = self.channels[id].take().filter(|o| o.count > 0) {
                                *self.other_counts.entry(old.topic).or_default() += old.count;
                            }
                            self.channels[id] = Some(Channel {
                                topic: c.topic.clone(),
                                known,
                                encoding,
                                count: 0,
                            });
                        }
                        Record::Attachment { header, data, .. } => {
                            self.attachments.push(LogAttachment {
                                name: header.name.clone(),
                                media_type: header.media_type.clone(),
                                data: data.into_owned(),
                            });
                        }
                        Record::Metadata(m) => {
                            self.metadata.insert(m.name.clone(), m.metadata.clone());
                        }
                        Record::Message { header, data } => {
                            self.salvaged += u64::from(self.salvaging);
                            self.data.clear();
                            self.data.extend_from_slice(&data);
                            return Ok(Raw::Message {
                                channel: header.channel_id,
                                sequence: header.sequence,
                                log_time: header.log_time,
                            });
                        }
                        // The summary section is never read (see the module docs).
                        Record::DataEnd(_) => {
                            self.finished = true;
                        }
                        _ => {}
                    }
                }
            }
        }
    }

    /// Once the data section before it is read: starts reading the chunk the end of the file
    /// cuts, if there is one, with a linear reader of its own that decompresses as the data
    /// comes and yields each record as soon as it is whole, so it ends (at the end of the file)
    /// after the chunk's last whole record. Returns whether there is more to read.
    fn salvage(&mut self) -> Result<bool> {
        let Some(at) = self.cut_chunk.take() else {
            return Ok(false);
        };
        use std::io::{Seek as _, SeekFrom};
        self.file.seek(SeekFrom::Start(at)).map_err(|e| Error::Io {
            path: self.path.clone(),
            source: e,
        })?;
        let opts = LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_record_length_limit(MAX_RECORD);
        self.reader = LinearReader::new_with_options(opts);
        self.readable = self.file_len;
        self.bytes_read = at;
        self.at_eof = false;
        self.salvaging = true;
        Ok(true)
    }

    /// The next message after `/run/start`, `None` at the end of the log.
    pub fn next_item(&mut self) -> Result<Option<Item>> {
        match self.next_message(true)? {
            Some(m) => m.decode(&self.path).map(Some),
            None => Ok(None),
        }
    }

    /// The next message after `/run/start`, with its JSON decoded now (`decode`) or left for
    /// the caller ([`Message::decode`]), so that a reading thread can leave part of the
    /// decoding to a fold thread that has time for it. Order and counts are checked here.
    /// Messages on topics this contract does not know (a newer minor version's, or another
    /// tool's) are counted and skipped.
    pub(crate) fn next_message(&mut self, decode: bool) -> Result<Option<Message>> {
        loop {
            match self.next_known(decode)? {
                Some(Some(m)) => return Ok(Some(m)),
                Some(None) => continue,
                None => return Ok(None),
            }
        }
    }

    /// [`LogReader::next_message`], with `Some(None)` for a message on an unknown topic.
    fn next_known(&mut self, decode: bool) -> Result<Option<Option<Message>>> {
        let Raw::Message {
            channel,
            sequence,
            log_time,
        } = self.next_raw()?
        else {
            if !self.saw_end && !self.truncated {
                // A complete file without /run/end: the run did not finish; treat as truncated.
                self.truncated = true;
            }
            return Ok(None);
        };
        if sequence <= self.last_sequence {
            return Err(self.err(format!(
                "message sequence {sequence} after {}: out of order",
                self.last_sequence
            )));
        }
        self.last_sequence = sequence;
        if self.saw_end {
            return Err(self.err(format!(
                "message {sequence} on {} comes after /run/end, which must be the last message",
                self.topic(channel)
            )));
        }
        if self.topic(channel) == topics::RUN_START {
            return Err(self.err(format!(
                "message {sequence} is a second /run/start: a log holds one run"
            )));
        }
        self.count(channel);
        let Some(chan) = self.channel(channel) else {
            return Ok(Some(None));
        };
        let Some(topic) = chan.known else {
            return Ok(Some(None));
        };
        let data = &self.data;
        if topic == topics::RUN_END {
            if data.len() > planscope_schemas::MAX_EVENT_BYTES {
                return Err(self.err(format!(
                    "message {sequence} on {topic} is {} bytes, over the {} it may have",
                    data.len(),
                    planscope_schemas::MAX_EVENT_BYTES
                )));
            }
            let end = serde_json::from_slice(data).map_err(|e| {
                self.err(format!("message {sequence} on {topic} does not parse: {e}"))
            })?;
            self.saw_end = true;
            return Ok(Some(Some(Message::Decoded(Item::End(end)))));
        }
        let encoding = match &chan.encoding {
            Ok(e) => *e,
            Err(name) => {
                return Err(self.err(format!(
                    "message {sequence} on {topic} has message encoding '{name}': planscope reads json, and protobuf on /samples, /nodes, /edges and /growth"
                )))
            }
        };
        Ok(Some(Some(if decode {
            Message::Decoded(decode_event(
                &self.path, sequence, log_time, topic, encoding, data,
            )?)
        } else {
            Message::Raw(RawEvent {
                sequence,
                log_time,
                topic,
                encoding,
                data: data.clone(),
            })
        })))
    }

    /// The embedded problem files (attachments under `problem/`), keyed by relative name, with
    /// the main file's name.
    pub fn problem_files(&self) -> Option<(String, BTreeMap<String, Vec<u8>>)> {
        let main = self
            .start
            .problem
            .attachment
            .strip_prefix(planscope_schemas::PROBLEM_ATTACHMENT_PREFIX)?
            .to_string();
        let files: BTreeMap<String, Vec<u8>> = self
            .attachments
            .iter()
            .filter_map(|a| {
                a.name
                    .strip_prefix(planscope_schemas::PROBLEM_ATTACHMENT_PREFIX)
                    .map(|n| (n.to_string(), a.data.clone()))
            })
            .collect();
        files.contains_key(&main).then_some((main, files))
    }
}

fn placeholder_start() -> RunStart {
    use planscope_schemas::*;
    RunStart {
        schema_version: String::new(),
        planner: PlannerInfo {
            name: String::new(),
            params: BTreeMap::new(),
            expansion_step: None,
        },
        problem: ProblemInfo {
            name: String::new(),
            sha256: String::new(),
            attachment: String::new(),
            dof: 0,
            dof_names: vec![],
            bounds: vec![],
            weights: vec![],
        },
        seed: 0,
        local_planner: LocalPlannerInfo {
            name: String::new(),
            resolution: 1.0,
        },
        distance: DistanceInfo {
            metric: String::new(),
            translation_weight: 0.0,
            rotation_weight: 0.0,
        },
        software: Software {
            name: String::new(),
            version: String::new(),
        },
        clock: Clock::Logical,
        started_at: None,
        goal_region: None,
        switch: None,
    }
}
