//! The inner lengths of the records the reader parses (channels, messages, attachments,
//! metadata), checked against the record's own bytes before mcap parses it: mcap reserves
//! memory for a string or a byte field as its length prefix says, so a damaged prefix inside an
//! intact record could otherwise ask for gigabytes.

/// MCAP opcodes of the records the reader parses.
pub const CHANNEL: u8 = 0x04;
/// See [`CHANNEL`].
pub const MESSAGE: u8 = 0x05;
/// See [`CHANNEL`].
pub const ATTACHMENT: u8 = 0x09;
/// See [`CHANNEL`].
pub const METADATA: u8 = 0x0C;

struct Cursor<'a> {
    data: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn skip(&mut self, n: u64) -> Option<()> {
        let end = (self.at as u64).checked_add(n)?;
        if end > self.data.len() as u64 {
            return None;
        }
        self.at = end as usize;
        Some(())
    }

    fn u32(&mut self) -> Option<u32> {
        let b = self.data.get(self.at..self.at + 4)?;
        self.at += 4;
        Some(u32::from_le_bytes(b.try_into().ok()?))
    }

    fn u64(&mut self) -> Option<u64> {
        let b = self.data.get(self.at..self.at + 8)?;
        self.at += 8;
        Some(u64::from_le_bytes(b.try_into().ok()?))
    }

    /// A string or byte field with a u32 length prefix.
    fn string(&mut self) -> Option<()> {
        let n = self.u32()?;
        self.skip(n as u64)
    }

    /// A map of strings: its byte length, then key-value pairs that fill it exactly.
    fn map(&mut self) -> Option<()> {
        let n = self.u32()? as u64;
        let end = (self.at as u64).checked_add(n)?;
        if end > self.data.len() as u64 {
            return None;
        }
        while (self.at as u64) < end {
            self.string()?;
            self.string()?;
        }
        (self.at as u64 == end).then_some(())
    }
}

/// Whether every inner length of the record `opcode` with body `data` fits in `data` (records of
/// other kinds: true, the reader does not parse them).
pub fn lengths_fit(opcode: u8, data: &[u8]) -> bool {
    let mut c = Cursor { data, at: 0 };
    let ok = match opcode {
        // id, schema id, topic, message encoding, metadata.
        CHANNEL => c
            .skip(4)
            .and_then(|_| c.string())
            .and_then(|_| c.string())
            .and_then(|_| c.map()),
        // channel id, sequence, log time, publish time; the rest is the payload.
        MESSAGE => c.skip(2 + 4 + 8 + 8),
        // log time, create time, name, media type, data (u64 length), CRC.
        ATTACHMENT => c
            .skip(16)
            .and_then(|_| c.string())
            .and_then(|_| c.string())
            .and_then(|_| c.u64())
            .and_then(|n| c.skip(n))
            .and_then(|_| c.skip(4)),
        METADATA => c.string().and_then(|_| c.map()),
        _ => Some(()),
    };
    ok.is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_past_the_record_is_refused() {
        let mut m = Vec::new();
        m.extend_from_slice(&4u32.to_le_bytes());
        m.extend_from_slice(b"name");
        m.extend_from_slice(&0u32.to_le_bytes());
        assert!(lengths_fit(METADATA, &m));
        m[0..4].copy_from_slice(&0xefff_ffffu32.to_le_bytes());
        assert!(!lengths_fit(METADATA, &m));
        // A map whose pairs overrun its byte length.
        let mut m = Vec::new();
        m.extend_from_slice(&0u32.to_le_bytes());
        m.extend_from_slice(&6u32.to_le_bytes());
        m.extend_from_slice(&1u32.to_le_bytes());
        m.push(b'k');
        m.extend_from_slice(&1u32.to_le_bytes());
        m.push(b'v');
        assert!(!lengths_fit(METADATA, &m));
        assert!(lengths_fit(0x0B, &[]));
    }
}
