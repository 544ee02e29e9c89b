//! Errors of reading and writing recordings. Each names what is wrong and where: the byte
//! offset in the file and, for frames, the frame's number (0-based, in file order).

use std::io;

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    #[error("i/o error: {0}")]
    Io(#[from] io::Error),

    #[error(
        "not a .shoal recording: the first 8 bytes are {found:02x?}, expected the magic {expected:02x?}"
    )]
    BadMagic { found: Vec<u8>, expected: [u8; 8] },

    #[error("the file ends at byte {len}, inside the header (which needs {needed} bytes)")]
    TruncatedHeader { len: u64, needed: u64 },

    #[error("unsupported recording format version {found} at byte 8 (this build reads version {supported})")]
    UnsupportedVersion { found: u16, supported: u16 },

    #[error("reserved header field at byte 10 is {found:#06x}, expected 0")]
    ReservedNotZero { found: u16 },

    #[error("header length {len} at byte 12 exceeds the limit of {max} bytes")]
    HeaderTooLarge { len: u64, max: u64 },

    #[error("header checksum mismatch (bytes 8..{end}): stored {stored:#010x}, computed {computed:#010x}")]
    HeaderCrc { end: u64, stored: u32, computed: u32 },

    #[error("header JSON at bytes 20..{end} is invalid: {message}")]
    HeaderJson { end: u64, message: String },

    #[error("invalid header for writing: {0}")]
    InvalidHeader(String),

    #[error("frame {frame} at byte {offset}: length field check failed (length {len}, stored check {stored:#010x}, computed {computed:#010x})")]
    FrameLengthCheck { frame: u64, offset: u64, len: u32, stored: u32, computed: u32 },

    #[error("frame {frame} at byte {offset}: length {len} exceeds the limit of {max} bytes")]
    FrameTooLarge { frame: u64, offset: u64, len: u64, max: u64 },

    #[error("frame {frame} at byte {offset}: CRC mismatch over {len} payload bytes (stored {stored:#010x}, computed {computed:#010x})")]
    FrameCrc { frame: u64, offset: u64, len: u32, stored: u32, computed: u32 },

    #[error("frame {frame}: malformed payload at byte {offset}: {what}")]
    FrameDecode { frame: u64, offset: u64, what: String },

    #[error("frame {index} is out of range: the recording has {count} whole frames")]
    FrameOutOfRange { index: usize, count: usize },

    #[error("the writer failed earlier and writes no more frames")]
    WriterFailed,
}
