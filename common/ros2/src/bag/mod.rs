//! Reading rosbag2 recordings as a stream: a bag directory (`metadata.yaml`
//! beside `.mcap` or `.db3` files, each possibly file-compressed as
//! `.mcap.zstd` / `.db3.zstd`) or one storage file, into raw messages
//! (topic, the ROS type the bag recorded, receive time, CDR bytes) in
//! receive-time order, with memory bounded by the largest MCAP chunk or
//! sqlite message, not by the bag's size.
//!
//! [`layout`] finds the files and the compression, [`mcap_stream`] and
//! [`sqlite_stream`] read one file each, and [`Messages`] merges the files
//! by time and undoes message compression. Decoding the CDR is left to
//! [`crate::msgs`].

pub mod layout;
pub mod mcap_stream;
pub mod sqlite_stream;

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::Read;
use std::path::{Path, PathBuf};

use layout::{Format, MessageCompression};
use mcap_stream::McapStream;
use sqlite_stream::SqliteStream;

/// The longest message data a message-compressed bag may decompress to: 512 MiB.
pub const MESSAGE_LIMIT: u64 = 512 << 20;

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    /// Topic name, absolute (`/rm_w/range_0`).
    pub topic: String,
    /// The ROS type the bag recorded for the topic (`sensor_msgs/msg/Range`):
    /// the MCAP channel's schema name, the sqlite `topics.type`.
    pub ros_type: String,
    /// Receive (log) time, ns since the epoch.
    pub time_ns: i64,
    /// CDR bytes with the encapsulation header.
    pub data: Vec<u8>,
}

/// Why a bag could not be read.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// A file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Not a bag: no `.mcap` or `.db3` file there.
    #[error("{0}: not a rosbag2 recording (no .mcap, .db3, .mcap.zstd or .db3.zstd file)")]
    NotABag(PathBuf),
    /// The MCAP file is corrupt.
    #[error("{path}: MCAP: {message}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the reader said.
        message: String,
    },
    /// The sqlite3 file is corrupt or not rosbag2's schema.
    #[error("{path}: sqlite3: {message}")]
    Sqlite {
        /// The file.
        path: PathBuf,
        /// What sqlite said.
        message: String,
    },
    /// A compressed file or message does not decompress.
    #[error("{path}: zstd: {message}")]
    Decompress {
        /// The file.
        path: PathBuf,
        /// What zstd said.
        message: String,
    },
    /// `metadata.yaml` declares a compression this reader does not read.
    #[error("{path}: unsupported {what}")]
    Unsupported {
        /// The metadata file.
        path: PathBuf,
        /// What is unsupported.
        what: String,
    },
}

/// Messages passed over while reading.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BagCounters {
    /// Messages on channels or topics not serialized as CDR, skipped.
    pub not_cdr: u64,
    /// Messages yielded with a receive time earlier than the one before
    /// (only a file read front to back can have them: `.mcap.zstd`, or an
    /// MCAP without chunk indexes, recorded out of order).
    pub out_of_order: u64,
}

/// What the file streams share: the counters and the data buffers handed
/// back for reuse (a camera bag's frames then reuse a few buffers instead
/// of faulting in fresh memory for each).
#[derive(Debug, Default)]
pub struct Shared {
    /// The counters.
    pub counters: BagCounters,
    /// Buffers to reuse.
    pub spare: Vec<Vec<u8>>,
}

/// Spare buffers kept for reuse.
const SPARE: usize = 4;

impl Shared {
    /// `data` in a reused buffer.
    pub fn buffer(&mut self, data: &[u8]) -> Vec<u8> {
        let mut v = self.spare.pop().unwrap_or_default();
        v.clear();
        v.extend_from_slice(data);
        v
    }
}

/// The storage files of a bag path, in name order.
pub fn storage_files(path: &Path) -> Result<Vec<PathBuf>, BagError> {
    Ok(layout::layout(path)?
        .files
        .into_iter()
        .map(|f| f.path)
        .collect())
}

/// Whether `path` looks like a rosbag2 recording (not a CSV table): it
/// has storage files, readable or not (a bag whose `metadata.yaml` names an
/// unsupported compression is a bag, and [`open`] says why it cannot read it).
pub fn is_bag(path: &Path) -> bool {
    matches!(
        layout::layout(path),
        Ok(_) | Err(BagError::Unsupported { .. })
    )
}

fn absolute(topic: &str) -> String {
    if topic.starts_with('/') {
        topic.to_owned()
    } else {
        format!("/{topic}")
    }
}

/// One storage file being read.
enum Stream {
    Mcap(Box<McapStream>),
    Sqlite(SqliteStream),
}

impl Stream {
    fn open(f: &layout::StorageFile) -> Result<Self, BagError> {
        Ok(match f.format {
            Format::Mcap => Stream::Mcap(Box::new(McapStream::open(&f.path, f.file_zstd)?)),
            Format::Sqlite3 => Stream::Sqlite(SqliteStream::open(&f.path, f.file_zstd)?),
        })
    }

    fn next_message(&mut self, c: &mut Shared) -> Option<Result<BagMessage, BagError>> {
        match self {
            Stream::Mcap(s) => s.next_message(c),
            Stream::Sqlite(s) => s.next_message(c),
        }
    }
}

/// The messages of a bag, in receive-time order (ties in file order, then
/// in the order within the file); an error ends the iteration.
pub struct Messages {
    files: Vec<PathBuf>,
    streams: Vec<Stream>,
    /// The next message of each file.
    heads: Vec<Option<BagMessage>>,
    /// (time, file, sequence) of each head, earliest first.
    queue: BinaryHeap<Reverse<(i64, usize, u64)>>,
    seq: u64,
    compression: MessageCompression,
    shared: Shared,
    last_ns: i64,
    pending_error: Option<BagError>,
    done: bool,
}

/// Opens the bag at `path` for reading, message by message.
pub fn open(path: &Path) -> Result<Messages, BagError> {
    let layout = layout::layout(path)?;
    let streams = layout
        .files
        .iter()
        .map(Stream::open)
        .collect::<Result<Vec<_>, _>>()?;
    let n = streams.len();
    let mut m = Messages {
        files: layout.files.into_iter().map(|f| f.path).collect(),
        streams,
        heads: vec![None; n],
        queue: BinaryHeap::new(),
        seq: 0,
        compression: layout.message_compression,
        shared: Shared::default(),
        last_ns: i64::MIN,
        pending_error: None,
        done: false,
    };
    for i in 0..n {
        m.refill(i)?;
    }
    Ok(m)
}

impl Messages {
    /// What was passed over so far.
    pub fn counters(&self) -> BagCounters {
        self.shared.counters
    }

    /// Hands a message's data back for reuse by the next messages (optional:
    /// saves allocating and faulting in a buffer per message).
    pub fn recycle(&mut self, data: Vec<u8>) {
        if self.shared.spare.len() < SPARE {
            self.shared.spare.push(data);
        }
    }

    /// Loads file `i`'s next message into its head.
    fn refill(&mut self, i: usize) -> Result<(), BagError> {
        let Some(next) = self.streams[i].next_message(&mut self.shared) else {
            return Ok(());
        };
        let mut m = next?;
        if self.compression == MessageCompression::Zstd {
            m.data = unzstd(&self.files[i], &m.data)?;
        }
        self.queue.push(Reverse((m.time_ns, i, self.seq)));
        self.seq += 1;
        self.heads[i] = Some(m);
        Ok(())
    }
}

/// One zstd frame's content, at most [`MESSAGE_LIMIT`] bytes.
fn unzstd(path: &Path, data: &[u8]) -> Result<Vec<u8>, BagError> {
    let err = |e: std::io::Error| BagError::Decompress {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let mut out = Vec::new();
    zstd::stream::read::Decoder::new(data)
        .map_err(err)?
        .take(MESSAGE_LIMIT + 1)
        .read_to_end(&mut out)
        .map_err(err)?;
    if out.len() as u64 > MESSAGE_LIMIT {
        return Err(BagError::Decompress {
            path: path.to_owned(),
            message: format!("a message decompresses to more than {MESSAGE_LIMIT} bytes"),
        });
    }
    Ok(out)
}

impl Iterator for Messages {
    type Item = Result<BagMessage, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        if let Some(e) = self.pending_error.take() {
            self.done = true;
            return Some(Err(e));
        }
        let Reverse((t, i, _)) = self.queue.pop()?;
        let m = self.heads[i].take()?;
        if t < self.last_ns {
            self.shared.counters.out_of_order += 1;
        }
        self.last_ns = self.last_ns.max(t);
        if let Err(e) = self.refill(i) {
            self.pending_error = Some(e);
        }
        Some(Ok(m))
    }
}

/// Every message of the bag at `path`, in time order (ties in file order).
/// Holds the whole bag in memory: for small bags; [`open`] streams.
pub fn read(path: &Path) -> Result<Vec<BagMessage>, BagError> {
    let mut out = open(path)?.collect::<Result<Vec<_>, _>>()?;
    out.sort_by_key(|m| m.time_ns);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_csv_is_not_a_bag() {
        let d = std::env::temp_dir().join(format!("ros2-bag-test-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let csv = d.join("t.csv");
        std::fs::write(&csv, "a,b\n").unwrap();
        assert!(!is_bag(&csv));
        assert!(!is_bag(&d));
        assert!(matches!(read(&d), Err(BagError::NotABag(_))));
        let bad = d.join("x.mcap");
        std::fs::write(&bad, b"not an mcap").unwrap();
        assert!(matches!(read(&bad), Err(BagError::Mcap { .. })));
        let bad = d.join("y.db3");
        std::fs::write(&bad, b"not a database at all, not at all").unwrap();
        assert!(matches!(read(&bad), Err(BagError::Sqlite { .. })));
        let bad = d.join("z.mcap.zstd");
        std::fs::write(&bad, b"not zstd").unwrap();
        assert!(matches!(
            read(&bad),
            Err(BagError::Mcap { .. } | BagError::Io { .. })
        ));
        std::fs::write(
            d.join("metadata.yaml"),
            "compression_mode: FILE\ncompression_format: lz4\n",
        )
        .unwrap();
        assert!(is_bag(&d));
        assert!(matches!(open(&d), Err(BagError::Unsupported { .. })));
        std::fs::remove_file(d.join("metadata.yaml")).unwrap();
        let bad = d.join("w.db3.zstd");
        std::fs::write(&bad, b"not zstd").unwrap();
        assert!(matches!(read(&bad), Err(BagError::Decompress { .. })));
        let _ = std::fs::remove_dir_all(&d);
    }
}
