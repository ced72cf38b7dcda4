//! Where a rosbag2 recording's messages are: its storage files (`.mcap`,
//! `.db3`, each possibly file-compressed as `.mcap.zstd` / `.db3.zstd`)
//! and the compression its `metadata.yaml` declares.
//!
//! rosbag2's file compression (`ros2 bag record --compression-mode file
//! --compression-format zstd`) renames each closed storage file to
//! `<name>.zstd` and writes `compression_mode: FILE`,
//! `compression_format: zstd`; message compression (`--compression-mode
//! message`) keeps the storage file's name and compresses each message's
//! data (`compression_mode: MESSAGE`). Upstream: ros2/rosbag2,
//! `rosbag2_compression/src/rosbag2_compression/compression_options.cpp`
//! and `sequential_compression_writer.cpp`.

use std::path::{Path, PathBuf};

use super::BagError;

/// A storage plugin's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MCAP (`rosbag2_storage_mcap`, the default since Iron).
    Mcap,
    /// sqlite3 (`rosbag2_storage_default_plugins`, Humble's default).
    Sqlite3,
}

/// One storage file of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StorageFile {
    /// The file.
    pub path: PathBuf,
    /// Its storage format.
    pub format: Format,
    /// Whether the whole file is one zstd stream (file compression).
    pub file_zstd: bool,
}

/// How each message's data is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageCompression {
    /// As serialized (CDR).
    None,
    /// Each message's data is one zstd frame (message compression).
    Zstd,
}

/// A bag's storage files (in name order) and its message compression.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The storage files.
    pub files: Vec<StorageFile>,
    /// The message compression `metadata.yaml` declares.
    pub message_compression: MessageCompression,
}

/// The storage format of a file name, and whether it is file-compressed.
fn classify(p: &Path) -> Option<(Format, bool)> {
    let name = p.file_name()?.to_str()?;
    let (stem, file_zstd) = match name.strip_suffix(".zstd") {
        Some(s) => (s, true),
        None => (name, false),
    };
    if stem.ends_with(".mcap") {
        Some((Format::Mcap, file_zstd))
    } else if stem.ends_with(".db3") {
        Some((Format::Sqlite3, file_zstd))
    } else {
        None
    }
}

fn storage_file(p: &Path) -> Option<StorageFile> {
    let (format, file_zstd) = classify(p)?;
    Some(StorageFile {
        path: p.to_owned(),
        format,
        file_zstd,
    })
}

/// The value of `key: value` lines in a `metadata.yaml` (quotes stripped).
fn yaml_value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines().find_map(|l| {
        let (k, v) = l.trim().split_once(':')?;
        (k.trim() == key).then(|| v.trim().trim_matches(|c| c == '\'' || c == '"'))
    })
}

/// The message compression declared by the `metadata.yaml` in `dir`, if any.
fn message_compression(dir: &Path) -> Result<MessageCompression, BagError> {
    let meta = dir.join("metadata.yaml");
    let Ok(text) = std::fs::read_to_string(&meta) else {
        return Ok(MessageCompression::None);
    };
    let mode = yaml_value(&text, "compression_mode").unwrap_or("");
    let format = yaml_value(&text, "compression_format").unwrap_or("");
    let unsupported = |what: String| BagError::Unsupported {
        path: meta.clone(),
        what,
    };
    match mode.to_ascii_uppercase().as_str() {
        "" | "NONE" => Ok(MessageCompression::None),
        "FILE" if format == "zstd" => Ok(MessageCompression::None),
        "MESSAGE" if format == "zstd" => Ok(MessageCompression::Zstd),
        "FILE" | "MESSAGE" => Err(unsupported(format!("compression_format {format:?}"))),
        _ => Err(unsupported(format!("compression_mode {mode:?}"))),
    }
}

/// The layout of the bag at `path`: a bag directory or one storage file.
pub fn layout(path: &Path) -> Result<Layout, BagError> {
    if path.is_file() {
        let f = storage_file(path).ok_or_else(|| BagError::NotABag(path.to_owned()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        return Ok(Layout {
            files: vec![f],
            message_compression: message_compression(dir)?,
        });
    }
    let rd = std::fs::read_dir(path).map_err(|source| BagError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut files: Vec<StorageFile> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .filter_map(|p| storage_file(&p))
        .collect();
    files.sort_by(|a, b| a.path.cmp(&b.path));
    if files.is_empty() {
        return Err(BagError::NotABag(path.to_owned()));
    }
    Ok(Layout {
        files,
        message_compression: message_compression(path)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_say_format_and_file_compression() {
        let c = |n: &str| classify(Path::new(n));
        assert_eq!(c("bag_0.mcap"), Some((Format::Mcap, false)));
        assert_eq!(c("bag_0.mcap.zstd"), Some((Format::Mcap, true)));
        assert_eq!(c("bag_0.db3"), Some((Format::Sqlite3, false)));
        assert_eq!(c("bag_0.db3.zstd"), Some((Format::Sqlite3, true)));
        assert_eq!(c("bag_0.db3-wal"), None);
        assert_eq!(c("metadata.yaml"), None);
        assert_eq!(c("table.csv.zstd"), None);
    }

    #[test]
    fn metadata_compression_modes() {
        let d = std::env::temp_dir().join(format!("ros2-bag-layout-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let meta = |mode: &str, format: &str| {
            std::fs::write(
                d.join("metadata.yaml"),
                format!("rosbag2_bagfile_information:\n  compression_format: {format}\n  compression_mode: {mode}\n  version: 9\n"),
            )
            .unwrap();
            message_compression(&d)
        };
        assert_eq!(meta("''", "''").unwrap(), MessageCompression::None);
        assert_eq!(meta("FILE", "zstd").unwrap(), MessageCompression::None);
        assert_eq!(meta("MESSAGE", "zstd").unwrap(), MessageCompression::Zstd);
        assert_eq!(meta("message", "zstd").unwrap(), MessageCompression::Zstd);
        assert!(matches!(
            meta("FILE", "lz4"),
            Err(BagError::Unsupported { .. })
        ));
        assert!(matches!(
            meta("STORAGE", "zstd"),
            Err(BagError::Unsupported { .. })
        ));
        let _ = std::fs::remove_dir_all(&d);
    }
}
