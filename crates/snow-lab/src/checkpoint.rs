//! Checkpoint files: a value saved with serde in a versioned, checksummed
//! binary file, written atomically.
//!
//! # Format
//! All integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `SNOWDEM` and a zero byte |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 2 + n | length n and UTF-8 text of the snow-lab version that wrote it |
//! | 8 | payload length p |
//! | 4 | CRC-32 (IEEE) of the payload |
//! | p | payload: the value in bincode 1 (varint integers, `f64` bit-exact) |
//!
//! A file of another format version or another snow-lab version is
//! refused: the layout of the saved state follows the code. So is a file
//! shorter or longer than its header says, or whose payload does not match
//! its checksum; nothing is decoded before the checksum matches, and the
//! decoder never reads past the payload's length.
//!
//! # Writing
//! [`write`] writes a temporary file beside the target, flushes it to disk
//! and renames it over the target: a reader sees the old checkpoint or the
//! new one, whole, never a part, whenever the writer is killed.

use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use bincode::Options;
use serde::de::DeserializeOwned;
use serde::Serialize;
use thiserror::Error;

/// First bytes of every checkpoint file.
pub const MAGIC: [u8; 8] = *b"SNOWDEM\0";

/// Version of the container and of the saved state's layout; raised with
/// every change of either.
pub const FORMAT_VERSION: u32 = 1;

/// The snow-lab version that writes checkpoints.
pub const WRITER_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A checkpoint that cannot be written or read.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// Not a snow-dem checkpoint.
    #[error("not a snow-dem checkpoint (it does not start with the magic bytes `SNOWDEM`)")]
    NotACheckpoint,
    /// Written by another version.
    #[error(
        "a checkpoint of format {format} written by snow-lab {writer}; this is format {FORMAT_VERSION}, \
         snow-lab {WRITER_VERSION}: resume it with the version that wrote it"
    )]
    Version {
        /// Its format version.
        format: u32,
        /// The snow-lab version that wrote it.
        writer: String,
    },
    /// Shorter or longer than its header says.
    #[error("a damaged checkpoint: {found} bytes where its header announces {expected}")]
    Length {
        /// Bytes the header announces.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The payload does not match its checksum.
    #[error("a damaged checkpoint: its payload's CRC-32 is {found:#010x}, its header says {expected:#010x}")]
    Checksum {
        /// The checksum in the header.
        expected: u32,
        /// The payload's checksum.
        found: u32,
    },
    /// The payload does not decode (or encode).
    #[error("a checkpoint whose content does not decode: {0}")]
    Payload(String),
}

/// The bincode options of the payload, reading at most `limit` bytes.
fn options(limit: u64) -> impl Options {
    bincode::DefaultOptions::new().with_limit(limit)
}

/// The header up to the payload's length: magic, format version and the
/// writer's version.
fn header() -> Vec<u8> {
    let version = WRITER_VERSION.as_bytes();
    let mut out = Vec::with_capacity(14 + version.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(version.len() as u16).to_le_bytes());
    out.extend_from_slice(version);
    out
}

/// `value` as the bytes of a checkpoint file.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CheckpointError> {
    let payload = options(u64::MAX)
        .serialize(value)
        .map_err(|e| CheckpointError::Payload(e.to_string()))?;
    let mut out = header();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// A writer that passes bytes on, counting them and their CRC-32.
struct Sealing<W> {
    inner: W,
    crc: crc32fast::Hasher,
    length: u64,
}

impl<W: Write> Write for Sealing<W> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(bytes)?;
        self.crc.update(&bytes[..n]);
        self.length += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Takes `n` bytes off the front of `rest`, or says the file is shorter
/// than its header needs.
fn take<'a>(rest: &mut &'a [u8], n: usize, total: usize) -> Result<&'a [u8], CheckpointError> {
    if rest.len() < n {
        return Err(CheckpointError::Length {
            expected: (total - rest.len() + n) as u64,
            found: total as u64,
        });
    }
    let (head, tail) = rest.split_at(n);
    *rest = tail;
    Ok(head)
}

/// The little-endian integer of the `n` (at most 8) bytes off the front
/// of `rest`.
fn word(rest: &mut &[u8], n: usize, total: usize) -> Result<u64, CheckpointError> {
    let head = take(rest, n, total)?;
    Ok(head.iter().rev().fold(0u64, |acc, &b| (acc << 8) | u64::from(b)))
}

/// The value in the bytes of a checkpoint file; anything else is refused
/// with what is wrong ([`CheckpointError`]).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CheckpointError> {
    let total = bytes.len();
    let mut rest = bytes;
    if rest.len() < MAGIC.len() || rest[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint);
    }
    rest = &rest[MAGIC.len()..];
    let format = word(&mut rest, 4, total)? as u32;
    let version_len = word(&mut rest, 2, total)? as usize;
    let writer = String::from_utf8_lossy(take(&mut rest, version_len, total)?).into_owned();
    if format != FORMAT_VERSION || writer != WRITER_VERSION {
        return Err(CheckpointError::Version { format, writer });
    }
    let length = word(&mut rest, 8, total)?;
    let expected = word(&mut rest, 4, total)? as u32;
    if rest.len() as u64 != length {
        return Err(CheckpointError::Length {
            expected: (total - rest.len()) as u64 + length,
            found: total as u64,
        });
    }
    let found = crc32fast::hash(rest);
    if found != expected {
        return Err(CheckpointError::Checksum { expected, found });
    }
    options(length)
        .deserialize(rest)
        .map_err(|e| CheckpointError::Payload(e.to_string()))
}

/// Writes `value` to `path` atomically: into a temporary file beside it,
/// flushed to disk, then renamed over it. The payload is streamed to the
/// file (its length and checksum filled in after it), so writing holds no
/// second copy of it in memory.
pub fn write<T: Serialize>(path: &Path, value: &T) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    let partial = path.with_file_name(name);
    let head = header();
    let mut file = std::io::BufWriter::new(std::fs::File::create(&partial).map_err(io)?);
    file.write_all(&head).map_err(io)?;
    file.write_all(&[0; 12]).map_err(io)?;
    let mut sealing = Sealing {
        inner: file,
        crc: crc32fast::Hasher::new(),
        length: 0,
    };
    options(u64::MAX)
        .serialize_into(&mut sealing, value)
        .map_err(|e| CheckpointError::Payload(e.to_string()))?;
    let (length, crc) = (sealing.length, sealing.crc.finalize());
    let mut file = sealing.inner.into_inner().map_err(|e| io(e.into_error()))?;
    file.seek(SeekFrom::Start(head.len() as u64)).map_err(io)?;
    file.write_all(&length.to_le_bytes()).map_err(io)?;
    file.write_all(&crc.to_le_bytes()).map_err(io)?;
    file.sync_all().map_err(io)?;
    drop(file);
    std::fs::rename(&partial, path).map_err(io)
}

/// Reads the value of the checkpoint file `path`.
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode(&bytes)
}
