//! Reader: the header up front, then frames one at a time (any `Read`), or by number through
//! an index of frame offsets (any `Read + Seek`; the viewer's scrubber).
//!
//! A file whose last record is incomplete — the run was killed while writing it — reads up
//! to its last whole frame and reports the cut in [`ReadSummary`]. A record whose length
//! check or CRC fails, or whose payload does not decode, is an error naming the frame and
//! the byte offset: that is damage, not a cut.

use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use super::codec::{decode_frame_of, peek_step_time};
use super::writer::{header_crc, MAX_FRAME_LEN, MAX_HEADER_LEN, PRELUDE_LEN, RECORD_HEAD_LEN};
use super::{Frame, Header, RecordError, FORMAT_VERSION, MAGIC, READ_VERSIONS};

/// How a read ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReadSummary {
    /// Whole frames read (or indexed).
    pub frames: u64,
    /// True when the file ends inside a frame record (a cut-off write).
    pub truncated: bool,
    /// Bytes after the last whole frame that were not read as a frame.
    pub bytes_ignored: u64,
}

/// Where one frame's record lies, and its step and time (read without decoding the frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameEntry {
    /// Byte offset of the record (its length field).
    pub offset: u64,
    /// Payload length, bytes.
    pub len: u32,
    /// World step index of the frame.
    pub step: u64,
    /// Simulated time, seconds.
    pub time: f64,
}

/// Every whole frame's record, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameIndex {
    /// One entry per whole frame, in file order.
    pub entries: Vec<FrameEntry>,
    /// How indexing ended: `frames` is `entries.len()`.
    pub summary: ReadSummary,
}

/// A whole recording in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The recording's header.
    pub header: Header,
    /// Every whole frame, in file order.
    pub frames: Vec<Frame>,
    /// How the read ended (a cut-off last record is reported here).
    pub summary: ReadSummary,
}

/// Reads a recording from `R`.
#[derive(Debug)]
pub struct RecordingReader<R> {
    inner: R,
    header: Header,
    header_end: u64,
    /// Offset of the next record the sequential reader reads; `inner` is kept there.
    pos: u64,
    summary: ReadSummary,
    done: bool,
    payload: Vec<u8>,
    index: Option<FrameIndex>,
}

/// What reading one record gave.
enum Record {
    Frame(Frame, u64),
    /// Clean end of file at a record boundary.
    End,
    /// The file ends inside a record after this many of its bytes.
    Cut(u64),
}

impl RecordingReader<BufReader<File>> {
    /// Opens the file at `path` and reads its header.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, RecordError> {
        Self::new(BufReader::new(File::open(path)?))
    }
}

impl<R: Read> RecordingReader<R> {
    /// Reads and checks the prelude and header from `inner`, leaving it at the first frame.
    pub fn new(mut inner: R) -> Result<Self, RecordError> {
        let mut pre = [0u8; PRELUDE_LEN as usize];
        let got = read_full(&mut inner, &mut pre)?;
        let seen = got.min(MAGIC.len());
        if pre[..seen] != MAGIC[..seen] {
            return Err(RecordError::BadMagic { found: pre[..seen].to_vec(), expected: MAGIC });
        }
        if got < pre.len() {
            return Err(RecordError::TruncatedHeader { len: got as u64, needed: PRELUDE_LEN });
        }
        let version = u16::from_le_bytes([pre[8], pre[9]]);
        if !READ_VERSIONS.contains(&version) {
            return Err(RecordError::UnsupportedVersion { found: version, supported: FORMAT_VERSION });
        }
        let reserved = u16::from_le_bytes([pre[10], pre[11]]);
        if reserved != 0 {
            return Err(RecordError::ReservedNotZero { found: reserved });
        }
        let len = u32::from_le_bytes([pre[12], pre[13], pre[14], pre[15]]) as u64;
        if len > MAX_HEADER_LEN {
            return Err(RecordError::HeaderTooLarge { len, max: MAX_HEADER_LEN });
        }
        let stored = u32::from_le_bytes([pre[16], pre[17], pre[18], pre[19]]);
        // `take` grows the buffer only as bytes arrive, so a cut file costs what it holds.
        let mut json = Vec::new();
        (&mut inner).take(len).read_to_end(&mut json)?;
        let header_end = PRELUDE_LEN + len;
        if (json.len() as u64) < len {
            return Err(RecordError::TruncatedHeader {
                len: PRELUDE_LEN + json.len() as u64,
                needed: header_end,
            });
        }
        let computed = header_crc(&pre[8..16], &json);
        if computed != stored {
            return Err(RecordError::HeaderCrc { end: header_end, stored, computed });
        }
        let mut header: Header = serde_json::from_slice(&json)
            .map_err(|e| RecordError::HeaderJson { end: header_end, message: e.to_string() })?;
        header.format_version = version;
        Ok(Self {
            inner,
            header,
            header_end,
            pos: header_end,
            summary: ReadSummary::default(),
            done: false,
            payload: Vec::new(),
            index: None,
        })
    }

    /// The recording's header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Byte offset of the first frame record.
    pub fn header_len(&self) -> u64 {
        self.header_end
    }

    /// The next frame in file order, or `None` at the end (see [`Self::summary`] for whether
    /// the file was cut off). After an error, reading stops: the next call returns `None`.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, RecordError> {
        if self.done {
            return Ok(None);
        }
        let frame_no = self.summary.frames;
        let version = self.header.format_version;
        match read_record(&mut self.inner, &mut self.payload, self.pos, frame_no, version) {
            Ok(Record::Frame(f, len)) => {
                self.pos += len;
                self.summary.frames += 1;
                Ok(Some(f))
            }
            Ok(Record::End) => {
                self.done = true;
                Ok(None)
            }
            Ok(Record::Cut(got)) => {
                self.done = true;
                self.summary.truncated = true;
                self.summary.bytes_ignored = got;
                Ok(None)
            }
            Err(e) => {
                self.done = true;
                Err(e)
            }
        }
    }

    /// The frames from here on, as an iterator.
    pub fn frames(&mut self) -> Frames<'_, R> {
        Frames { reader: self }
    }

    /// How sequential reading has gone so far; final once [`Self::next_frame`] returned `None`.
    pub fn summary(&self) -> ReadSummary {
        self.summary
    }

    /// The underlying reader.
    pub fn into_inner(self) -> R {
        self.inner
    }
}

impl<R: Read + Seek> RecordingReader<R> {
    /// The index of every whole frame, built on first use by walking the record heads (the
    /// length fields and their checks; payload CRCs are checked when a frame is read).
    pub fn index(&mut self) -> Result<&FrameIndex, RecordError> {
        if self.index.is_none() {
            let index = self.build_index();
            // Leave the sequential reader where it was, whatever indexing did.
            self.inner.seek(SeekFrom::Start(self.pos))?;
            self.index = Some(index?);
        }
        Ok(self.index.as_ref().expect("index was just built"))
    }

    /// Number of whole frames in the file.
    pub fn frame_count(&mut self) -> Result<usize, RecordError> {
        Ok(self.index()?.entries.len())
    }

    /// Frame number `i` (0-based, file order), read and checked. Sequential reading is not
    /// disturbed.
    pub fn read_frame(&mut self, i: usize) -> Result<Frame, RecordError> {
        let index = self.index()?;
        let Some(entry) = index.entries.get(i).copied() else {
            return Err(RecordError::FrameOutOfRange { index: i, count: index.entries.len() });
        };
        self.inner.seek(SeekFrom::Start(entry.offset))?;
        let version = self.header.format_version;
        let got = read_record(&mut self.inner, &mut self.payload, entry.offset, i as u64, version);
        self.inner.seek(SeekFrom::Start(self.pos))?;
        match got? {
            Record::Frame(f, _) => Ok(f),
            // The index saw a whole record here; the file has shrunk since.
            Record::End | Record::Cut(_) => Err(RecordError::Io(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                format!("frame {i} at byte {} is no longer whole", entry.offset),
            ))),
        }
    }

    fn build_index(&mut self) -> Result<FrameIndex, RecordError> {
        let file_len = self.inner.seek(SeekFrom::End(0))?;
        let mut index = FrameIndex::default();
        let mut offset = self.header_end;
        while offset < file_len {
            let frame = index.entries.len() as u64;
            let left = file_len - offset;
            let cut = |mut index: FrameIndex| {
                index.summary = ReadSummary { frames: frame, truncated: true, bytes_ignored: left };
                Ok(index)
            };
            if left < RECORD_HEAD_LEN {
                return cut(index);
            }
            self.inner.seek(SeekFrom::Start(offset))?;
            let mut head = [0u8; RECORD_HEAD_LEN as usize];
            self.inner.read_exact(&mut head)?;
            let len = check_record_head(&head, offset, frame)?;
            if left < RECORD_HEAD_LEN + len as u64 {
                return cut(index);
            }
            let mut st = [0u8; 16];
            let n = (len as usize).min(16);
            self.inner.read_exact(&mut st[..n])?;
            let Some((step, time)) = peek_step_time(&st[..n]) else {
                return Err(RecordError::FrameDecode {
                    frame,
                    offset: offset + RECORD_HEAD_LEN,
                    what: format!("payload of {len} bytes is shorter than its step and time"),
                });
            };
            index.entries.push(FrameEntry { offset, len, step, time });
            offset += RECORD_HEAD_LEN + len as u64;
        }
        index.summary.frames = index.entries.len() as u64;
        Ok(index)
    }
}

/// Iterator over a reader's remaining frames.
#[derive(Debug)]
pub struct Frames<'a, R> {
    reader: &'a mut RecordingReader<R>,
}

impl<R: Read> Iterator for Frames<'_, R> {
    type Item = Result<Frame, RecordError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.reader.next_frame().transpose()
    }
}

/// Reads a whole recording: header, every whole frame, and how the read ended.
pub fn read_all<R: Read>(inner: R) -> Result<Recording, RecordError> {
    let mut reader = RecordingReader::new(inner)?;
    let frames = reader.frames().collect::<Result<Vec<_>, _>>()?;
    Ok(Recording { header: reader.header, frames, summary: reader.summary })
}

/// Checks a record head; returns the payload length.
fn check_record_head(
    head: &[u8; RECORD_HEAD_LEN as usize],
    offset: u64,
    frame: u64,
) -> Result<u32, RecordError> {
    let len_bytes = [head[0], head[1], head[2], head[3]];
    let len = u32::from_le_bytes(len_bytes);
    let stored = u32::from_le_bytes([head[4], head[5], head[6], head[7]]);
    let computed = crc32fast::hash(&len_bytes);
    if stored != computed {
        return Err(RecordError::FrameLengthCheck { frame, offset, len, stored, computed });
    }
    if len as u64 > MAX_FRAME_LEN {
        return Err(RecordError::FrameTooLarge { frame, offset, len: len as u64, max: MAX_FRAME_LEN });
    }
    Ok(len)
}

/// Reads the record at the reader's current position (file offset `offset`).
fn read_record<R: Read>(
    inner: &mut R,
    payload: &mut Vec<u8>,
    offset: u64,
    frame: u64,
    version: u16,
) -> Result<Record, RecordError> {
    let mut head = [0u8; RECORD_HEAD_LEN as usize];
    let got = read_full(inner, &mut head)?;
    if got == 0 {
        return Ok(Record::End);
    }
    if got < head.len() {
        return Ok(Record::Cut(got as u64));
    }
    let len = check_record_head(&head, offset, frame)?;
    payload.clear();
    inner.take(len as u64).read_to_end(payload)?;
    if payload.len() < len as usize {
        return Ok(Record::Cut(RECORD_HEAD_LEN + payload.len() as u64));
    }
    let stored = u32::from_le_bytes([head[8], head[9], head[10], head[11]]);
    let computed = crc32fast::hash(payload);
    if stored != computed {
        return Err(RecordError::FrameCrc { frame, offset, len, stored, computed });
    }
    let f = decode_frame_of(payload, version).map_err(|e| RecordError::FrameDecode {
        frame,
        offset: offset + RECORD_HEAD_LEN + e.at as u64,
        what: e.what,
    })?;
    Ok(Record::Frame(f, RECORD_HEAD_LEN + len as u64))
}

/// Fills `buf` as far as the input goes; returns the bytes read (less than `buf.len()` only
/// at end of input).
fn read_full<R: Read>(r: &mut R, buf: &mut [u8]) -> io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}
