//! The MCAP file format as the recorder writes it: records laid out by hand, each chunk's records
//! gathered in one buffer and compressed in one call.
//!
//! The mcap crate's writer streams every field of every message into the compressor (seven
//! calls a message, each with its own CRC update and compressor bookkeeping), and for LZ4 that
//! per-call cost is more than the compression itself. Here a chunk is plain bytes until it is
//! closed, then checksummed and compressed once; everything else is MCAP as the specification
//! has it (<https://mcap.dev/spec>): magic, header, data section (schemas, channels,
//! attachments, metadata, chunks each followed by its message indexes), data end, a summary
//! (schemas, channels, statistics, chunk, attachment and metadata indexes), summary offsets,
//! footer, magic. Nothing seeks: a chunk is written whole, lengths included, so a process killed
//! mid-run leaves a file readable up to its last chunk. The mcap crate still reads every log
//! (`tests/mcap_file.rs` checks the two against each other).

use std::collections::BTreeMap;
use std::io::{self, Write};

const MAGIC: &[u8] = &[0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n'];

mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const ATTACHMENT: u8 = 0x09;
    pub const ATTACHMENT_INDEX: u8 = 0x0A;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// How chunks are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// Chunks stored as they are.
    None,
    /// LZ4 frames: about a third of zstd's CPU for about 1.5 times its bytes on planscope's
    /// events (the default).
    #[default]
    Lz4,
    /// zstd at this level: the smallest logs.
    Zstd(i32),
}

impl Compression {
    fn name(self) -> &'static str {
        match self {
            Compression::None => "",
            Compression::Lz4 => "lz4",
            Compression::Zstd(_) => "zstd",
        }
    }
}

/// A record's bytes, built in place: the opcode, a length filled in by [`Rec::end`], the fields.
struct Rec<'a> {
    buf: &'a mut Vec<u8>,
    start: usize,
}

impl<'a> Rec<'a> {
    fn begin(buf: &'a mut Vec<u8>, opcode: u8) -> Self {
        buf.push(opcode);
        let start = buf.len();
        buf.extend_from_slice(&[0; 8]);
        Rec { buf, start }
    }
    fn u8(&mut self, v: u8) -> &mut Self {
        self.buf.push(v);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.buf.extend_from_slice(s.as_bytes());
        self
    }
    fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.buf.extend_from_slice(b);
        self
    }
    fn map(&mut self, m: &BTreeMap<String, String>) -> &mut Self {
        let at = self.buf.len();
        self.u32(0);
        for (k, v) in m {
            self.str(k).str(v);
        }
        self.patch_u32(at);
        self
    }
    /// Fills in the u32 byte length of what follows `at` (a map's or an array's).
    fn patch_u32(&mut self, at: usize) {
        let len = (self.buf.len() - at - 4) as u32;
        self.buf[at..at + 4].copy_from_slice(&len.to_le_bytes());
    }
    fn end(self) {
        let len = (self.buf.len() - self.start - 8) as u64;
        self.buf[self.start..self.start + 8].copy_from_slice(&len.to_le_bytes());
    }
}

struct ChunkIndex {
    start_time: u64,
    end_time: u64,
    offset: u64,
    length: u64,
    index_offsets: BTreeMap<u16, u64>,
    index_length: u64,
    compressed_size: u64,
    uncompressed_size: u64,
}

/// An MCAP file being written to `W`: header first, [`McapFile::finish`] for the summary.
pub(crate) struct McapFile<W: Write> {
    out: W,
    /// Bytes written to `out` so far: every offset of the summary is one of these.
    pos: u64,
    data_crc: crc32fast::Hasher,
    compression: Compression,
    zstd: Option<zstd::bulk::Compressor<'static>>,
    /// The open chunk's records, uncompressed.
    chunk: Vec<u8>,
    chunk_times: Option<(u64, u64)>,
    /// The open chunk's message offsets by channel, for its message indexes.
    chunk_messages: BTreeMap<u16, Vec<(u64, u64)>>,
    /// Records about to be written (a chunk and its indexes, a schema, ...), reused.
    scratch: Vec<u8>,
    packed: Vec<u8>,
    schemas: Vec<(u16, String, String, Vec<u8>)>,
    channels: Vec<(u16, u16, String, String)>,
    chunk_indexes: Vec<ChunkIndex>,
    attachment_indexes: Vec<(u64, u64, u64, u64, u64, String, String)>,
    metadata_indexes: Vec<(u64, u64, String)>,
    message_count: u64,
    times: Option<(u64, u64)>,
    channel_counts: BTreeMap<u16, u64>,
}

impl<W: Write> McapFile<W> {
    /// Writes the magic and the header record.
    pub(crate) fn new(
        out: W,
        profile: &str,
        library: &str,
        compression: Compression,
    ) -> io::Result<Self> {
        let zstd = match compression {
            Compression::Zstd(level) => Some(zstd::bulk::Compressor::new(level)?),
            _ => None,
        };
        let mut f = McapFile {
            out,
            pos: 0,
            data_crc: crc32fast::Hasher::new(),
            compression,
            zstd,
            chunk: Vec::new(),
            chunk_times: None,
            chunk_messages: BTreeMap::new(),
            scratch: Vec::new(),
            packed: Vec::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            message_count: 0,
            times: None,
            channel_counts: BTreeMap::new(),
        };
        f.emit(|buf| {
            buf.extend_from_slice(MAGIC);
            let mut r = Rec::begin(buf, op::HEADER);
            r.str(profile).str(library);
            r.end();
        })?;
        Ok(f)
    }

    /// Writes to the data section what `build` puts in the scratch buffer; returns its length.
    fn emit(&mut self, build: impl FnOnce(&mut Vec<u8>)) -> io::Result<u64> {
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        build(&mut buf);
        let written = self.write_data(&buf);
        let length = buf.len() as u64;
        self.scratch = buf;
        written.map(|()| length)
    }

    /// Writes to the data section, which the data-end record's CRC covers.
    fn write_data(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.data_crc.update(bytes);
        self.write_raw(bytes)
    }

    fn write_raw(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out.write_all(bytes)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Writes a schema record; ids count from 1 (0 means "no schema" in MCAP).
    pub(crate) fn add_schema(
        &mut self,
        name: &str,
        encoding: &str,
        data: &[u8],
    ) -> io::Result<u16> {
        let id = self.schemas.len() as u16 + 1;
        self.emit(|buf| schema_record(buf, id, name, encoding, data))?;
        self.schemas
            .push((id, name.into(), encoding.into(), data.to_vec()));
        Ok(id)
    }

    /// Writes a channel record (no channel metadata); ids count from 0.
    pub(crate) fn add_channel(
        &mut self,
        schema: u16,
        topic: &str,
        encoding: &str,
    ) -> io::Result<u16> {
        let id = self.channels.len() as u16;
        self.emit(|buf| channel_record(buf, id, schema, topic, encoding))?;
        self.channels
            .push((id, schema, topic.into(), encoding.into()));
        Ok(id)
    }

    /// Writes an attachment record (outside any chunk) and indexes it.
    pub(crate) fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> io::Result<()> {
        let offset = self.pos;
        let length = self.emit(|buf| {
            let mut r = Rec::begin(buf, op::ATTACHMENT);
            r.u64(0).u64(0).str(name).str(media_type);
            r.u64(data.len() as u64).bytes(data);
            // The attachment's CRC covers its fields before the CRC itself.
            let crc = crc32fast::hash(&r.buf[r.start + 8..]);
            r.u32(crc);
            r.end();
        })?;
        self.attachment_indexes.push((
            offset,
            length,
            0,
            0,
            data.len() as u64,
            name.into(),
            media_type.into(),
        ));
        Ok(())
    }

    /// Writes a metadata record (outside any chunk) and indexes it.
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        entries: &BTreeMap<String, String>,
    ) -> io::Result<()> {
        let offset = self.pos;
        let length = self.emit(|buf| {
            let mut r = Rec::begin(buf, op::METADATA);
            r.str(name).map(entries);
            r.end();
        })?;
        self.metadata_indexes.push((offset, length, name.into()));
        Ok(())
    }

    /// Adds a message to the open chunk.
    pub(crate) fn message(&mut self, channel: u16, sequence: u32, log_time: u64, data: &[u8]) {
        self.message_with(channel, sequence, log_time, |out| {
            out.extend_from_slice(data);
            Ok::<(), std::convert::Infallible>(())
        })
        .unwrap_or_else(|e| match e {});
    }

    /// Adds a message whose data `write` appends to the chunk itself (no copy through a
    /// buffer of its own); on an error the chunk is left as it was.
    pub(crate) fn message_with<E>(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        write: impl FnOnce(&mut Vec<u8>) -> Result<(), E>,
    ) -> Result<(), E> {
        let offset = self.chunk.len();
        let mut r = Rec::begin(&mut self.chunk, op::MESSAGE);
        r.u16(channel).u32(sequence).u64(log_time).u64(log_time);
        if let Err(e) = write(r.buf) {
            self.chunk.truncate(offset);
            return Err(e);
        }
        r.end();
        self.chunk_messages
            .entry(channel)
            .or_default()
            .push((log_time, offset as u64));
        self.chunk_times = Some(match self.chunk_times {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        self.message_count += 1;
        *self.channel_counts.entry(channel).or_default() += 1;
        Ok(())
    }

    /// Bytes of the open chunk, uncompressed.
    pub(crate) fn chunk_len(&self) -> usize {
        self.chunk.len()
    }

    /// Closes the open chunk (if it holds anything): compressed in one call, written with its
    /// message indexes, then handed to the OS.
    pub(crate) fn flush_chunk(&mut self) -> io::Result<()> {
        let Some((start_time, end_time)) = self.chunk_times.take() else {
            return self.out.flush();
        };
        let uncompressed_crc = crc32fast::hash(&self.chunk);
        let uncompressed_size = self.chunk.len() as u64;
        self.packed.clear();
        let packed: &[u8] = match self.compression {
            Compression::None => &self.chunk,
            Compression::Zstd(_) => {
                let z = self.zstd.as_mut().expect("a zstd context for zstd chunks");
                self.packed
                    .reserve(zstd::zstd_safe::compress_bound(self.chunk.len()));
                z.compress_to_buffer(&self.chunk, &mut self.packed)?;
                &self.packed
            }
            Compression::Lz4 => {
                let mut enc = lz4::EncoderBuilder::new()
                    // The chunk's CRC covers the data; MCAP readers do not all check LZ4's own.
                    .checksum(lz4::ContentChecksum::NoChecksum)
                    .block_checksum(lz4::liblz4::BlockChecksum::NoBlockChecksum)
                    // Linked blocks copy each block's last 64 KiB aside for the next one, for
                    // no smaller chunks on these messages.
                    .block_mode(lz4::BlockMode::Independent)
                    .block_size(lz4::BlockSize::Max64KB)
                    .build(std::mem::take(&mut self.packed))?;
                enc.write_all(&self.chunk)?;
                let (packed, result) = enc.finish();
                result?;
                self.packed = packed;
                &self.packed
            }
        };
        let compressed_size = packed.len() as u64;
        let chunk_offset = self.pos;
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        let mut r = Rec::begin(&mut buf, op::CHUNK);
        r.u64(start_time)
            .u64(end_time)
            .u64(uncompressed_size)
            .u32(uncompressed_crc);
        r.str(self.compression.name());
        r.u64(compressed_size);
        // The record's length counts the compressed bytes that follow the header.
        let len = (r.buf.len() - r.start - 8) as u64 + compressed_size;
        r.buf[r.start..r.start + 8].copy_from_slice(&len.to_le_bytes());
        let chunk_length = buf.len() as u64 + compressed_size;
        // The compressed bytes go to the file as they are, not through another copy.
        self.data_crc.update(&buf);
        self.data_crc.update(packed);
        self.out.write_all(&buf)?;
        self.out.write_all(packed)?;
        self.pos += chunk_length;
        buf.clear();
        let mut index_offsets = BTreeMap::new();
        for (&channel, entries) in &self.chunk_messages {
            index_offsets.insert(channel, chunk_offset + chunk_length + buf.len() as u64);
            let mut r = Rec::begin(&mut buf, op::MESSAGE_INDEX);
            r.u16(channel).u32((entries.len() * 16) as u32);
            for &(t, o) in entries {
                r.u64(t).u64(o);
            }
            r.end();
        }
        let index_length = buf.len() as u64;
        self.write_data(&buf)?;
        self.scratch = buf;
        self.out.flush()?;
        self.chunk_indexes.push(ChunkIndex {
            start_time,
            end_time,
            offset: chunk_offset,
            length: chunk_length,
            index_offsets,
            index_length,
            compressed_size,
            uncompressed_size,
        });
        self.times = Some(match self.times {
            None => (start_time, end_time),
            Some((a, b)) => (a.min(start_time), b.max(end_time)),
        });
        self.chunk.clear();
        self.chunk_messages.clear();
        Ok(())
    }

    /// Closes the open chunk and writes the data end, the summary, the footer and the closing
    /// magic.
    /// Nothing may be written after it.
    pub(crate) fn finish(&mut self) -> io::Result<()> {
        self.flush_chunk()?;
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        let crc = self.data_crc.clone().finalize();
        let mut r = Rec::begin(&mut buf, op::DATA_END);
        r.u32(crc);
        r.end();
        self.write_raw(&buf)?;
        buf.clear();

        let summary_start = self.pos;
        let mut groups: Vec<(u8, usize, usize)> = Vec::new();
        let mut group = |buf: &mut Vec<u8>, opcode: u8, from: usize| {
            if buf.len() > from {
                groups.push((opcode, from, buf.len() - from));
            }
        };
        let from = buf.len();
        for (id, name, encoding, data) in &self.schemas {
            schema_record(&mut buf, *id, name, encoding, data);
        }
        group(&mut buf, op::SCHEMA, from);
        let from = buf.len();
        for (id, schema, topic, encoding) in &self.channels {
            channel_record(&mut buf, *id, *schema, topic, encoding);
        }
        group(&mut buf, op::CHANNEL, from);
        let from = buf.len();
        let (start, end) = self.times.unwrap_or((0, 0));
        let mut r = Rec::begin(&mut buf, op::STATISTICS);
        r.u64(self.message_count)
            .u16(self.schemas.len() as u16)
            .u32(self.channels.len() as u32)
            .u32(self.attachment_indexes.len() as u32)
            .u32(self.metadata_indexes.len() as u32)
            .u32(self.chunk_indexes.len() as u32)
            .u64(start)
            .u64(end);
        let at = r.buf.len();
        r.u32(0);
        for (&channel, &n) in &self.channel_counts {
            r.u16(channel).u64(n);
        }
        r.patch_u32(at);
        r.end();
        group(&mut buf, op::STATISTICS, from);
        let from = buf.len();
        for c in &self.chunk_indexes {
            let mut r = Rec::begin(&mut buf, op::CHUNK_INDEX);
            r.u64(c.start_time)
                .u64(c.end_time)
                .u64(c.offset)
                .u64(c.length);
            let at = r.buf.len();
            r.u32(0);
            for (&channel, &offset) in &c.index_offsets {
                r.u16(channel).u64(offset);
            }
            r.patch_u32(at);
            r.u64(c.index_length)
                .str(self.compression.name())
                .u64(c.compressed_size)
                .u64(c.uncompressed_size);
            r.end();
        }
        group(&mut buf, op::CHUNK_INDEX, from);
        let from = buf.len();
        for (offset, length, log_time, create_time, size, name, media_type) in
            &self.attachment_indexes
        {
            let mut r = Rec::begin(&mut buf, op::ATTACHMENT_INDEX);
            r.u64(*offset)
                .u64(*length)
                .u64(*log_time)
                .u64(*create_time)
                .u64(*size)
                .str(name)
                .str(media_type);
            r.end();
        }
        group(&mut buf, op::ATTACHMENT_INDEX, from);
        let from = buf.len();
        for (offset, length, name) in &self.metadata_indexes {
            let mut r = Rec::begin(&mut buf, op::METADATA_INDEX);
            r.u64(*offset).u64(*length).str(name);
            r.end();
        }
        group(&mut buf, op::METADATA_INDEX, from);
        let summary_offset_start = summary_start + buf.len() as u64;
        for (opcode, from, len) in groups {
            let mut r = Rec::begin(&mut buf, op::SUMMARY_OFFSET);
            r.u8(opcode)
                .u64(summary_start + from as u64)
                .u64(len as u64);
            r.end();
        }
        buf.push(op::FOOTER);
        buf.extend_from_slice(&20u64.to_le_bytes());
        buf.extend_from_slice(&summary_start.to_le_bytes());
        buf.extend_from_slice(&summary_offset_start.to_le_bytes());
        // The summary CRC covers the summary and the footer up to the CRC itself.
        let crc = crc32fast::hash(&buf);
        buf.extend_from_slice(&crc.to_le_bytes());
        buf.extend_from_slice(MAGIC);
        self.write_raw(&buf)?;
        self.scratch = buf;
        self.out.flush()
    }
}

fn schema_record(buf: &mut Vec<u8>, id: u16, name: &str, encoding: &str, data: &[u8]) {
    let mut r = Rec::begin(buf, op::SCHEMA);
    r.u16(id)
        .str(name)
        .str(encoding)
        .u32(data.len() as u32)
        .bytes(data);
    r.end();
}

fn channel_record(buf: &mut Vec<u8>, id: u16, schema: u16, topic: &str, encoding: &str) {
    let mut r = Rec::begin(buf, op::CHANNEL);
    r.u16(id)
        .u16(schema)
        .str(topic)
        .str(encoding)
        .map(&BTreeMap::new());
    r.end();
}
