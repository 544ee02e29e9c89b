//! Errors of reading and writing recordings. Each names what is wrong and where: the byte
//! offset in the file and, for frames, the frame's number (0-based, in file order).

use std::io;

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// Reading or writing the file failed.
    #[error("{0}")]
    Io(#[from] io::Error),

    /// The file does not start with the `.shoal` magic bytes.
    #[error(
        "not a .shoal recording: the first 8 bytes are {found:02x?}, expected the magic {expected:02x?}"
    )]
    BadMagic {
        /// The file's first bytes (up to 8).
        found: Vec<u8>,
        /// The magic a recording starts with.
        expected: [u8; 8],
    },

    /// The file ends before its header does.
    #[error("the file ends at byte {len}, inside the header (which needs {needed} bytes)")]
    TruncatedHeader {
        /// Bytes the file holds.
        len: u64,
        /// Bytes the prelude and header need.
        needed: u64,
    },

    /// The format version at byte 8 is not one this build reads.
    #[error(
        "unsupported recording format version {found} at byte 8 (this build reads versions 1 to {supported})"
    )]
    UnsupportedVersion {
        /// The file's format version.
        found: u16,
        /// The newest format version this build reads (it reads every one from 1).
        supported: u16,
    },

    /// The reserved prelude field at byte 10 is not zero.
    #[error("reserved header field at byte 10 is {found:#06x}, expected 0")]
    ReservedNotZero {
        /// The field's value.
        found: u16,
    },

    /// The header length at byte 12 is over the limit.
    #[error("header length {len} at byte 12 exceeds the limit of {max} bytes")]
    HeaderTooLarge {
        /// The stored header length, bytes.
        len: u64,
        /// The largest header accepted, bytes.
        max: u64,
    },

    /// The header's CRC-32 does not match its bytes.
    #[error("header checksum mismatch (bytes 8..{end}): stored {stored:#010x}, computed {computed:#010x}")]
    HeaderCrc {
        /// Byte offset where the header ends.
        end: u64,
        /// The checksum stored in the prelude.
        stored: u32,
        /// The checksum of the bytes read.
        computed: u32,
    },

    /// The header's JSON does not parse as a [`Header`](super::Header).
    #[error("header JSON at bytes 20..{end} is invalid: {message}")]
    HeaderJson {
        /// Byte offset where the header ends.
        end: u64,
        /// The JSON parser's message.
        message: String,
    },

    /// The header given to the writer cannot be written (a non-finite number, JSON that does
    /// not serialize, or JSON over the size limit).
    #[error("invalid header for writing: {0}")]
    InvalidHeader(String),

    /// A frame record's length field does not match its own check.
    #[error("frame {frame} at byte {offset}: length field check failed (length {len}, stored check {stored:#010x}, computed {computed:#010x})")]
    FrameLengthCheck {
        /// The frame's number, 0-based in file order.
        frame: u64,
        /// Byte offset of the frame's record in the file.
        offset: u64,
        /// The stored payload length, bytes.
        len: u32,
        /// The length's stored CRC-32.
        stored: u32,
        /// The CRC-32 of the length as read.
        computed: u32,
    },

    /// A frame's payload is longer than the limit.
    #[error("frame {frame} at byte {offset}: length {len} exceeds the limit of {max} bytes")]
    FrameTooLarge {
        /// The frame's number, 0-based in file order.
        frame: u64,
        /// Byte offset of the frame's record in the file.
        offset: u64,
        /// The payload length, bytes.
        len: u64,
        /// The largest payload accepted, bytes.
        max: u64,
    },

    /// A frame's payload does not match its CRC-32.
    #[error("frame {frame} at byte {offset}: CRC mismatch over {len} payload bytes (stored {stored:#010x}, computed {computed:#010x})")]
    FrameCrc {
        /// The frame's number, 0-based in file order.
        frame: u64,
        /// Byte offset of the frame's record in the file.
        offset: u64,
        /// The payload length, bytes.
        len: u32,
        /// The payload's stored CRC-32.
        stored: u32,
        /// The CRC-32 of the payload as read.
        computed: u32,
    },

    /// A frame's payload passed its checks but does not decode.
    #[error("frame {frame}: malformed payload at byte {offset}: {what}")]
    FrameDecode {
        /// The frame's number, 0-based in file order.
        frame: u64,
        /// Byte offset in the file where decoding failed.
        offset: u64,
        /// What was wrong there.
        what: String,
    },

    /// A frame asked for by number is not in the recording.
    #[error("frame {index} is out of range: the recording has {count} whole frames")]
    FrameOutOfRange {
        /// The frame asked for, 0-based.
        index: usize,
        /// Number of whole frames in the recording.
        count: usize,
    },

    /// An earlier write failed, so the writer refuses more frames.
    #[error("the writer failed earlier and writes no more frames")]
    WriterFailed,
}
