//! One sqlite3 storage file (rosbag2's `topics` and `messages` tables) as a
//! stream of messages with bounded memory.
//!
//! A reader thread walks the messages in `(timestamp, id)` order, through
//! rosbag2's `timestamp_idx` when the file has it (else sqlite sorts only
//! the small `(timestamp, id)` rows, spilling to its temporary files when
//! they outgrow its cache, and each message's data is fetched by id), and
//! hands them over through a channel of [`IN_FLIGHT`] messages. A
//! file-compressed `.db3.zstd` is first decompressed, streaming, into a
//! temporary file (sqlite reads files, not streams), deleted when the
//! reader is done.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use super::{absolute, BagError, BagMessage, Shared};

/// Messages read ahead of the consumer.
pub const IN_FLIGHT: usize = 2;

/// A message or a skip (not CDR), from the reader thread.
enum Item {
    Message(BagMessage),
    NotCdr,
}

/// An open sqlite3 file.
pub struct SqliteStream {
    rx: Receiver<Result<Item, BagError>>,
    /// Data buffers handed back to the reader thread for reuse.
    back: SyncSender<Vec<u8>>,
}

/// A temporary file, deleted on drop.
struct TempFile(PathBuf);

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Decompresses the zstd stream `path` into a temporary `.db3`.
fn decompress(path: &Path) -> Result<TempFile, BagError> {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp =
        TempFile(std::env::temp_dir().join(format!("crossing-bag-{}-{n}.db3", std::process::id())));
    let io = |source| BagError::Io {
        path: path.to_owned(),
        source,
    };
    let src = std::fs::File::open(path).map_err(io)?;
    let mut dst = std::fs::File::create(&tmp.0).map_err(|source| BagError::Io {
        path: tmp.0.clone(),
        source,
    })?;
    zstd::stream::copy_decode(src, &mut dst).map_err(|e| BagError::Decompress {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    Ok(tmp)
}

impl SqliteStream {
    /// Opens `path` (a zstd stream of a `.db3` if `file_zstd`).
    pub fn open(path: &Path, file_zstd: bool) -> Result<Self, BagError> {
        let tmp = if file_zstd {
            Some(decompress(path)?)
        } else {
            None
        };
        let db_path = tmp.as_ref().map_or(path, |t| t.0.as_path()).to_owned();
        let err = |e: rusqlite::Error| BagError::Sqlite {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let db = rusqlite::Connection::open_with_flags(
            &db_path,
            rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY,
        )
        .map_err(err)?;
        let topics = topics(&db).map_err(err)?;
        let (tx, rx) = sync_channel(IN_FLIGHT);
        let (back, spare) = sync_channel(IN_FLIGHT + 2);
        let shown = path.to_owned();
        std::thread::Builder::new()
            .name("bag-db3".into())
            .spawn(move || {
                let _tmp = tmp;
                if let Err(message) = walk(&db, &topics, &tx, &spare) {
                    let _ = tx.send(Err(BagError::Sqlite {
                        path: shown,
                        message,
                    }));
                }
            })
            .map_err(|source| BagError::Io {
                path: path.to_owned(),
                source,
            })?;
        Ok(SqliteStream { rx, back })
    }

    /// The next CDR message, `None` at the end.
    pub fn next_message(&mut self, shared: &mut Shared) -> Option<Result<BagMessage, BagError>> {
        while let Some(b) = shared.spare.pop() {
            if let Err(std::sync::mpsc::TrySendError::Full(b)) = self.back.try_send(b) {
                shared.spare.push(b);
                break;
            }
        }
        loop {
            match self.rx.recv().ok()? {
                Ok(Item::Message(m)) => return Some(Ok(m)),
                Ok(Item::NotCdr) => shared.counters.not_cdr += 1,
                Err(e) => return Some(Err(e)),
            }
        }
    }
}

/// A topic row: name, type, whether CDR.
type Topic = (String, String, bool);

fn topics(db: &rusqlite::Connection) -> rusqlite::Result<HashMap<i64, Topic>> {
    let mut st = db.prepare("SELECT id, name, type, serialization_format FROM topics")?;
    let rows = st.query_map([], |r| {
        Ok((
            r.get::<_, i64>(0)?,
            (
                absolute(&r.get::<_, String>(1)?),
                r.get::<_, String>(2)?,
                r.get::<_, String>(3)? == "cdr",
            ),
        ))
    })?;
    rows.collect()
}

/// Messages in time order, straight from the table: possible when sqlite
/// walks an index in that order (rosbag2's `timestamp_idx`), not when it
/// would sort whole rows, data and all.
const IN_ORDER: &str = "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id";

/// Whether `IN_ORDER` runs without sorting (no temporary b-tree in its plan).
fn walks_an_index(db: &rusqlite::Connection) -> rusqlite::Result<bool> {
    let mut st = db.prepare(&format!("EXPLAIN QUERY PLAN {IN_ORDER}"))?;
    let details = st.query_map([], |r| r.get::<_, String>(3))?;
    for d in details {
        if d?.contains("TEMP B-TREE") {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The message of `topic_id`, or a skip if its topic is not CDR.
fn item(
    topics: &HashMap<i64, Topic>,
    topic_id: i64,
    time_ns: i64,
    blob: &[u8],
    spare: &Receiver<Vec<u8>>,
) -> Result<Item, String> {
    match topics.get(&topic_id) {
        Some((_, _, false)) => Ok(Item::NotCdr),
        Some((name, ros_type, true)) => {
            let mut data = spare.try_recv().unwrap_or_default();
            data.clear();
            data.extend_from_slice(blob);
            Ok(Item::Message(BagMessage {
                topic: name.clone(),
                ros_type: ros_type.clone(),
                time_ns,
                data,
            }))
        }
        None => Err(format!(
            "a message on topic {topic_id}, not in the topics table"
        )),
    }
}

/// Sends every message in time order; stops early when the consumer is gone.
fn walk(
    db: &rusqlite::Connection,
    topics: &HashMap<i64, Topic>,
    tx: &SyncSender<Result<Item, BagError>>,
    spare: &Receiver<Vec<u8>>,
) -> Result<(), String> {
    let s = |e: rusqlite::Error| e.to_string();
    if !walks_an_index(db).map_err(s)? {
        return walk_by_id(db, topics, tx, spare);
    }
    let mut st = db.prepare(IN_ORDER).map_err(s)?;
    let mut rows = st.query([]).map_err(s)?;
    while let Some(row) = rows.next().map_err(s)? {
        let (topic_id, time_ns) = (row.get(0).map_err(s)?, row.get(1).map_err(s)?);
        let blob = row.get_ref(2).and_then(|v| Ok(v.as_blob()?)).map_err(s)?;
        if tx
            .send(Ok(item(topics, topic_id, time_ns, blob, spare)?))
            .is_err()
        {
            return Ok(());
        }
    }
    Ok(())
}

/// [`walk`] without a time index: sorts the `(timestamp, id)` rows only
/// and fetches each message's data by id.
fn walk_by_id(
    db: &rusqlite::Connection,
    topics: &HashMap<i64, Topic>,
    tx: &SyncSender<Result<Item, BagError>>,
    spare: &Receiver<Vec<u8>>,
) -> Result<(), String> {
    let s = |e: rusqlite::Error| e.to_string();
    let mut order = db
        .prepare("SELECT id, timestamp FROM messages ORDER BY timestamp, id")
        .map_err(s)?;
    let mut fetch = db
        .prepare("SELECT topic_id, data FROM messages WHERE id = ?1")
        .map_err(s)?;
    let mut rows = order.query([]).map_err(s)?;
    while let Some(row) = rows.next().map_err(s)? {
        let (id, time_ns): (i64, i64) = (row.get(0).map_err(s)?, row.get(1).map_err(s)?);
        let item = fetch
            .query_row([id], |r| {
                let blob = r.get_ref(1)?.as_blob()?;
                Ok(item(topics, r.get(0)?, time_ns, blob, spare))
            })
            .map_err(s)??;
        if tx.send(Ok(item)).is_err() {
            return Ok(());
        }
    }
    Ok(())
}
