//! Reading rosbag2 recordings: a bag directory (`metadata.yaml` beside
//! `.mcap` or `.db3` files) or one `.mcap` / `.db3` file, into time-ordered
//! raw messages (topic, ROS type, receive time, CDR bytes).
//!
//! MCAP through the `mcap` crate (chunked, zstd or lz4 compressed, or
//! plain); sqlite3 through `rusqlite` with rosbag2's `topics` and
//! `messages` tables. Decoding the CDR is left to [`crate::msgs`].

use std::path::{Path, PathBuf};

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    /// Topic name, absolute (`/rm_w/range_0`).
    pub topic: String,
    /// ROS type (`sensor_msgs/msg/Range`).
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
    #[error("{0}: not a rosbag2 recording (no .mcap or .db3 file)")]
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
}

fn storage_file(p: &Path) -> bool {
    matches!(
        p.extension().and_then(|e| e.to_str()),
        Some("mcap") | Some("db3")
    )
}

/// The storage files of a bag path, in name order.
pub fn storage_files(path: &Path) -> Result<Vec<PathBuf>, BagError> {
    if path.is_file() {
        return if storage_file(path) {
            Ok(vec![path.to_owned()])
        } else {
            Err(BagError::NotABag(path.to_owned()))
        };
    }
    let rd = std::fs::read_dir(path).map_err(|source| BagError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && storage_file(p))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(BagError::NotABag(path.to_owned()));
    }
    Ok(files)
}

/// Whether `path` looks like a rosbag2 recording (not a CSV table).
pub fn is_bag(path: &Path) -> bool {
    storage_files(path).is_ok()
}

fn absolute(topic: &str) -> String {
    if topic.starts_with('/') {
        topic.to_owned()
    } else {
        format!("/{topic}")
    }
}

fn read_mcap(path: &Path, out: &mut Vec<BagMessage>) -> Result<(), BagError> {
    let bytes = std::fs::read(path).map_err(|source| BagError::Io {
        path: path.to_owned(),
        source,
    })?;
    let err = |e: mcap::McapError| BagError::Mcap {
        path: path.to_owned(),
        message: e.to_string(),
    };
    for m in mcap::MessageStream::new(&bytes).map_err(err)? {
        let m = m.map_err(err)?;
        let ros_type = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        out.push(BagMessage {
            topic: absolute(&m.channel.topic),
            ros_type,
            time_ns: i64::try_from(m.log_time).unwrap_or(i64::MAX),
            data: m.data.into_owned(),
        });
    }
    Ok(())
}

fn read_db3(path: &Path, out: &mut Vec<BagMessage>) -> Result<(), BagError> {
    let err = |e: rusqlite::Error| BagError::Sqlite {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let db =
        rusqlite::Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
            .map_err(err)?;
    let mut st = db
        .prepare(
            "SELECT t.name, t.type, m.timestamp, m.data FROM messages m \
             JOIN topics t ON m.topic_id = t.id ORDER BY m.timestamp, m.id",
        )
        .map_err(err)?;
    let rows = st
        .query_map([], |r| {
            Ok(BagMessage {
                topic: absolute(&r.get::<_, String>(0)?),
                ros_type: r.get(1)?,
                time_ns: r.get(2)?,
                data: r.get(3)?,
            })
        })
        .map_err(err)?;
    for r in rows {
        out.push(r.map_err(err)?);
    }
    Ok(())
}

/// Every message of the bag at `path`, in time order (ties in file order).
pub fn read(path: &Path) -> Result<Vec<BagMessage>, BagError> {
    let mut out = Vec::new();
    for f in storage_files(path)? {
        if f.extension().and_then(|e| e.to_str()) == Some("mcap") {
            read_mcap(&f, &mut out)?;
        } else {
            read_db3(&f, &mut out)?;
        }
    }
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
        let _ = std::fs::remove_dir_all(&d);
    }
}
