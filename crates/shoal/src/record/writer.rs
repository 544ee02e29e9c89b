//! Streaming writer: the prelude and header once, then one record per frame, each written
//! with a single `write_all` and (by default) flushed, so that a run killed at any moment
//! leaves every frame before the one being written readable.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::codec::encode_frame;
use super::{Frame, Header, RecordError, FORMAT_VERSION, MAGIC};

/// Largest header the reader accepts, bytes. A resolved scene of a thousand-fish reef is a
/// few kilobytes; this bounds what a corrupt length field can make the reader allocate.
pub(crate) const MAX_HEADER_LEN: u64 = 16 << 20;
/// Largest frame payload the reader accepts, bytes: about 7 million fishes.
pub(crate) const MAX_FRAME_LEN: u64 = 1 << 30;
/// Bytes before the header JSON: magic, version, reserved, length, CRC.
pub(crate) const PRELUDE_LEN: u64 = 20;
/// Bytes before each frame payload: length, length check, payload CRC.
pub(crate) const RECORD_HEAD_LEN: u64 = 12;

/// Writes a `.shoal` recording to `W`, frame by frame.
#[derive(Debug)]
pub struct RecordingWriter<W: Write> {
    out: W,
    /// Reused record buffer: record head then payload.
    buf: Vec<u8>,
    flush_each_frame: bool,
    frames: u64,
    bytes: u64,
    failed: bool,
}

impl RecordingWriter<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and writes the header.
    pub fn create(path: impl AsRef<Path>, header: &Header) -> Result<Self, RecordError> {
        Self::new(BufWriter::new(File::create(path)?), header)
    }
}

impl<W: Write> RecordingWriter<W> {
    /// Writes the prelude and `header` to `out` (and flushes it). `header.format_version`
    /// is ignored: the file is always written at [`FORMAT_VERSION`].
    pub fn new(mut out: W, header: &Header) -> Result<Self, RecordError> {
        check_header(header)?;
        let json = serde_json::to_vec(header).map_err(|e| RecordError::InvalidHeader(e.to_string()))?;
        if json.len() as u64 > MAX_HEADER_LEN {
            return Err(RecordError::InvalidHeader(format!(
                "{} bytes of header JSON exceed the limit of {MAX_HEADER_LEN}",
                json.len()
            )));
        }
        let mut buf = Vec::with_capacity(PRELUDE_LEN as usize + json.len());
        buf.extend_from_slice(&MAGIC);
        buf.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        buf.extend_from_slice(&0u16.to_le_bytes());
        buf.extend_from_slice(&(json.len() as u32).to_le_bytes());
        let crc = header_crc(&buf[8..16], &json);
        buf.extend_from_slice(&crc.to_le_bytes());
        buf.extend_from_slice(&json);
        out.write_all(&buf)?;
        out.flush()?;
        let bytes = buf.len() as u64;
        Ok(Self { out, buf, flush_each_frame: true, frames: 0, bytes, failed: false })
    }

    /// Continues a recording whose prelude, header and `frames` whole frames (`bytes` bytes in
    /// all) are already in `out`, which is positioned at their end: a run resumed from a
    /// snapshot appends to the recording it was killed writing.
    pub fn resume(out: W, frames: u64, bytes: u64) -> Self {
        Self { out, buf: Vec::new(), flush_each_frame: true, frames, bytes, failed: false }
    }

    /// Whether to flush `W` after every frame (default: yes). Flushing hands each frame to
    /// the operating system, so a killed process loses nothing written; it does not sync to
    /// disk (call `get_mut().sync_data()` on a `File` for that).
    pub fn set_flush_each_frame(&mut self, on: bool) {
        self.flush_each_frame = on;
    }

    /// Appends one frame.
    ///
    /// After an i/o error the file may end in a partial record, which readers treat as a cut-off
    /// tail; the writer then refuses further frames rather than append after the gap.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), RecordError> {
        if self.failed {
            return Err(RecordError::WriterFailed);
        }
        self.buf.clear();
        self.buf.resize(RECORD_HEAD_LEN as usize, 0);
        encode_frame(frame, &mut self.buf);
        let len = self.buf.len() as u64 - RECORD_HEAD_LEN;
        if len > MAX_FRAME_LEN {
            return Err(RecordError::FrameTooLarge {
                frame: self.frames,
                offset: self.bytes,
                len,
                max: MAX_FRAME_LEN,
            });
        }
        let len_bytes = (len as u32).to_le_bytes();
        let payload_crc = crc32fast::hash(&self.buf[RECORD_HEAD_LEN as usize..]);
        self.buf[0..4].copy_from_slice(&len_bytes);
        self.buf[4..8].copy_from_slice(&crc32fast::hash(&len_bytes).to_le_bytes());
        self.buf[8..12].copy_from_slice(&payload_crc.to_le_bytes());

        let written = self.out.write_all(&self.buf).and_then(|()| {
            if self.flush_each_frame {
                self.out.flush()
            } else {
                Ok(())
            }
        });
        if let Err(e) = written {
            self.failed = true;
            return Err(e.into());
        }
        self.frames += 1;
        self.bytes += self.buf.len() as u64;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames_written(&self) -> u64 {
        self.frames
    }

    /// Bytes written so far (prelude, header and whole frame records).
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Flushes `W`.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        Ok(self.out.flush()?)
    }

    /// The underlying writer.
    pub fn get_ref(&self) -> &W {
        &self.out
    }

    /// The underlying writer, mutably (e.g. to sync a file). Writing to it directly corrupts
    /// the recording.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.out
    }

    /// Flushes and returns the underlying writer. A recording needs no trailer: dropping the
    /// writer without calling this leaves a valid file too, once `W` is flushed.
    pub fn finish(mut self) -> Result<W, RecordError> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// CRC32 over the prelude's version, reserved and length fields, then the header JSON.
pub(crate) fn header_crc(prelude_fields: &[u8], json: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(prelude_fields);
    h.update(json);
    h.finalize()
}

/// JSON has no NaN or infinity: serde_json would write `null`, which would not read back.
fn check_header(h: &Header) -> Result<(), RecordError> {
    if !h.dt.is_finite() {
        return Err(RecordError::InvalidHeader(format!("dt is {}", h.dt)));
    }
    for s in &h.species {
        if !s.body_length.is_finite() {
            return Err(RecordError::InvalidHeader(format!(
                "species `{}` has body_length {}",
                s.name, s.body_length
            )));
        }
    }
    Ok(())
}
