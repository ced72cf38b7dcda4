//! Bounded recordings: one JSON Lines stream written as numbered segments in
//! a directory, rotated by size or age, closed segments compressed (zstd),
//! oldest segments deleted beyond a retention limit; and the reader that
//! takes such a directory (or one plain or compressed file) as one recording.
//!
//! Layout of a stream directory: `000000.jsonl.zst`, `000001.jsonl.zst`, …,
//! and the open segment `000007.jsonl` (plain, so a crash leaves readable
//! lines). A segment is compressed to `N.jsonl.zst.tmp` and renamed, so a
//! `.zst` file is always whole; when both `N.jsonl` and `N.jsonl.zst`
//! exist (a crash between rename and delete) the `.zst` wins.
//!
//! Writes are batched and flushed at least every [`SegmentConfig::flush_ms`]:
//! a crash loses at most that much (and, through a [`StreamRecorder`], the
//! [`DRAIN_EVERY`] its lines wait in the queue), and the reader reports the torn last line
//! it then finds. A failed write (disk full) closes the segment, counts the
//! lines it loses, and the next write after a back-off opens a new segment:
//! recording resumes by itself when space returns.
//!
//! [`StreamRecorder`] runs the writer on its own thread behind a bounded
//! queue, so the caller (a decider) never waits for the disk; the thread
//! takes what is queued every [`DRAIN_EVERY`] rather than waking for each
//! line, so that recording costs the caller no thread hand-off.

use std::fs::{self, File};
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use zstd::zstd_safe::{CCtx, CParameter};

use crate::record::ReadError;

/// How a stream is cut, compressed and bounded (the wheelchair's `[record]`
/// settings table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentConfig {
    /// Close a segment once it holds this many bytes (uncompressed).
    pub segment_bytes: u64,
    /// Close a segment once it is this old (s), whatever its size.
    pub segment_seconds: u64,
    /// Delete the oldest closed segments while the stream's directory holds
    /// more than this (bytes on disk, all segments).
    pub retention_bytes: u64,
    /// Compress closed segments (zstd).
    pub compress: bool,
    /// zstd level for closed segments (1 fast … 19 small).
    pub compress_level: i32,
    /// Flush buffered lines at least this often (ms): the most a crash loses.
    pub flush_ms: u64,
}

impl Default for SegmentConfig {
    fn default() -> Self {
        SegmentConfig {
            // Small and short segments: the open one is the only
            // uncompressed data on disk (at full rates the decisions grow
            // by about 22 KB/s raw, so at most 1.3 MB), and a closed one
            // compresses about 45 to 1.
            segment_bytes: 4 << 20,
            segment_seconds: 60,
            // A small robot disk: 1 GiB per stream directory.
            retention_bytes: 1 << 30,
            compress: true,
            // Level 3 compresses decision logs about as well as level 9
            // (47:1 against 48:1) in a seventh of the time and with far
            // less memory.
            compress_level: 3,
            flush_ms: 1000,
        }
    }
}

impl SegmentConfig {
    /// Refuses settings that cannot work.
    pub fn validate(&self) -> Result<(), String> {
        if self.segment_bytes == 0 || self.segment_seconds == 0 {
            return Err("record.segment_bytes and record.segment_seconds must be > 0".into());
        }
        if self.retention_bytes < self.segment_bytes {
            return Err(format!(
                "record.retention_bytes ({}) must be at least record.segment_bytes ({})",
                self.retention_bytes, self.segment_bytes
            ));
        }
        if !(1..=22).contains(&self.compress_level) {
            return Err("record.compress_level must be 1..=22".into());
        }
        if self.flush_ms == 0 || self.flush_ms > 1000 {
            return Err("record.flush_ms must be 1..=1000".into());
        }
        Ok(())
    }
}

/// What a stream's writer counted; all monotonic except `disk_bytes`.
#[derive(Debug, Default)]
pub struct RecordCounters {
    /// Lines written to a file (and flushed or still buffered).
    pub written: AtomicU64,
    /// Lines lost: queue full, or a failed write/flush.
    pub dropped: AtomicU64,
    /// I/O errors (write, flush, open, compress, delete).
    pub errors: AtomicU64,
    /// Segments closed.
    pub segments: AtomicU64,
    /// Segments deleted by the retention limit.
    pub deleted: AtomicU64,
    /// Bytes of the stream's segments on disk (after the last rotation or flush).
    pub disk_bytes: AtomicU64,
}

/// A snapshot of [`RecordCounters`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordStats {
    /// Lines written.
    pub written: u64,
    /// Lines lost.
    pub dropped: u64,
    /// I/O errors.
    pub errors: u64,
    /// Segments closed.
    pub segments: u64,
    /// Segments deleted by retention.
    pub deleted: u64,
    /// Bytes on disk.
    pub disk_bytes: u64,
}

impl RecordCounters {
    /// The current values.
    pub fn snapshot(&self) -> RecordStats {
        let g = |a: &AtomicU64| a.load(Ordering::Relaxed);
        RecordStats {
            written: g(&self.written),
            dropped: g(&self.dropped),
            errors: g(&self.errors),
            segments: g(&self.segments),
            deleted: g(&self.deleted),
            disk_bytes: g(&self.disk_bytes),
        }
    }
}

/// One segment file found in a stream directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SegmentFile {
    /// Its number (order in the stream).
    pub index: u64,
    /// Its path.
    pub path: PathBuf,
    /// Compressed (`.jsonl.zst`).
    pub compressed: bool,
}

/// The segments of a stream directory, in order; a `.zst` hides a plain
/// file of the same number (the crash window of compression).
pub fn list_segments(dir: &Path) -> std::io::Result<Vec<SegmentFile>> {
    let mut out: Vec<SegmentFile> = Vec::new();
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let (stem, compressed) = if let Some(s) = name.strip_suffix(".jsonl.zst") {
            (s, true)
        } else if let Some(s) = name.strip_suffix(".jsonl") {
            (s, false)
        } else {
            continue;
        };
        let Ok(index) = stem.parse::<u64>() else {
            continue;
        };
        out.push(SegmentFile {
            index,
            path,
            compressed,
        });
    }
    // Same index: the compressed one first, then drop the plain duplicate.
    out.sort_by_key(|s| (s.index, !s.compressed));
    out.dedup_by_key(|s| s.index);
    Ok(out)
}

fn segment_path(dir: &Path, index: u64, compressed: bool) -> PathBuf {
    dir.join(format!(
        "{index:06}.jsonl{}",
        if compressed { ".zst" } else { "" }
    ))
}

fn dir_bytes(dir: &Path) -> u64 {
    list_segments(dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|s| fs::metadata(&s.path).ok())
        .map(|m| m.len())
        .sum()
}

/// The open segment.
struct Open {
    index: u64,
    w: BufWriter<File>,
    bytes: u64,
    opened: Instant,
    /// Lines in the buffer, not yet flushed: lost if the flush fails.
    unflushed: u64,
}

/// Writes one stream as rotated segments (single-threaded; see
/// [`StreamRecorder`] for the threaded form).
pub struct SegmentWriter {
    dir: PathBuf,
    cfg: SegmentConfig,
    next_index: u64,
    open: Option<Open>,
    /// After a failure, do not retry opening before this.
    retry_at: Option<Instant>,
    last_flush: Instant,
    counters: Arc<RecordCounters>,
    line: Vec<u8>,
    /// The zstd context every closed segment is compressed with: made at
    /// the first compression and kept, so its tables (a few MB at level 3)
    /// are allocated once per writer, not once per segment.
    compressor: Option<CCtx<'static>>,
}

impl SegmentWriter {
    /// Starts a new recording in `dir` (created if missing). Segments of an
    /// earlier run in `dir` are removed first: a new run is a new recording,
    /// as a single recording file is truncated.
    pub fn create(dir: &Path, cfg: SegmentConfig) -> std::io::Result<Self> {
        fs::create_dir_all(dir)?;
        for s in list_segments(dir)? {
            fs::remove_file(&s.path)?;
        }
        Ok(SegmentWriter {
            dir: dir.to_owned(),
            cfg,
            next_index: 0,
            open: None,
            retry_at: None,
            last_flush: Instant::now(),
            counters: Arc::new(RecordCounters::default()),
            line: Vec::with_capacity(512),
            compressor: None,
        })
    }

    /// The counters (shared; readable from other threads).
    pub fn counters(&self) -> Arc<RecordCounters> {
        self.counters.clone()
    }

    fn fail(&mut self, what: &str, e: &std::io::Error) {
        let first = self.counters.errors.fetch_add(1, Ordering::Relaxed) == 0;
        if first || self.retry_at.is_none() {
            tracing::error!(dir = %self.dir.display(), "recording: {what} failed: {e}; lines are counted as dropped until it works again");
        }
        self.retry_at = Some(Instant::now() + Duration::from_millis(self.cfg.flush_ms));
    }

    /// Drops the open segment after a failure, without flushing its buffer
    /// again, counting the lines it held as lost.
    fn abandon(&mut self) {
        if let Some(o) = self.open.take() {
            self.counters
                .dropped
                .fetch_add(o.unflushed, Ordering::Relaxed);
            self.counters
                .written
                .fetch_sub(o.unflushed, Ordering::Relaxed);
            let (_file, _buffer) = o.w.into_parts();
        }
    }

    fn ensure_open(&mut self) -> bool {
        if self.open.is_some() {
            return true;
        }
        if let Some(t) = self.retry_at {
            if Instant::now() < t {
                return false;
            }
        }
        let index = self.next_index;
        match File::create(segment_path(&self.dir, index, false)) {
            Ok(f) => {
                self.next_index += 1;
                if self.retry_at.take().is_some() {
                    tracing::info!(dir = %self.dir.display(), segment = index, "recording resumed");
                }
                self.open = Some(Open {
                    index,
                    w: BufWriter::with_capacity(64 << 10, f),
                    bytes: 0,
                    opened: Instant::now(),
                    unflushed: 0,
                });
                true
            }
            Err(e) => {
                self.fail("opening a segment", &e);
                false
            }
        }
    }

    /// Appends one value as a line (buffered). A value that cannot be
    /// written is counted in `dropped`, never returned as an error: the
    /// caller goes on.
    pub fn write<T: Serialize>(&mut self, v: &T) {
        self.line.clear();
        if let Err(e) = serde_json::to_writer(&mut self.line, v) {
            self.fail("encoding a line", &std::io::Error::other(e));
            self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        self.line.push(b'\n');
        if !self.ensure_open() {
            self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        let o = self.open.as_mut().expect("opened above");
        match o.w.write_all(&self.line) {
            Ok(()) => {
                o.bytes += self.line.len() as u64;
                o.unflushed += 1;
                self.counters.written.fetch_add(1, Ordering::Relaxed);
            }
            Err(e) => {
                self.counters.dropped.fetch_add(1, Ordering::Relaxed);
                self.fail("writing", &e);
                self.abandon();
                return;
            }
        }
        let rotate = o.bytes >= self.cfg.segment_bytes
            || o.opened.elapsed() >= Duration::from_secs(self.cfg.segment_seconds);
        if rotate {
            self.rotate();
        } else if self.last_flush.elapsed() >= Duration::from_millis(self.cfg.flush_ms) {
            self.flush();
        }
    }

    /// Flushes buffered lines to the file (call at least every `flush_ms`;
    /// [`StreamRecorder`] does). Also closes a segment past its age.
    pub fn flush(&mut self) {
        self.last_flush = Instant::now();
        if let Some(o) = &mut self.open {
            if o.opened.elapsed() >= Duration::from_secs(self.cfg.segment_seconds) {
                self.rotate();
                return;
            }
            match o.w.flush() {
                Ok(()) => o.unflushed = 0,
                Err(e) => {
                    self.fail("flushing", &e);
                    self.abandon();
                }
            }
        }
        self.counters
            .disk_bytes
            .store(dir_bytes(&self.dir), Ordering::Relaxed);
    }

    /// Closes the open segment: flush, compress, apply retention.
    pub fn rotate(&mut self) {
        let Some(mut o) = self.open.take() else {
            return;
        };
        if let Err(e) = o.w.flush() {
            self.open = Some(o);
            self.fail("flushing", &e);
            self.abandon();
            return;
        }
        drop(o.w);
        self.counters.segments.fetch_add(1, Ordering::Relaxed);
        if self.cfg.compress {
            let level = self.cfg.compress_level;
            let done = compressor(&mut self.compressor, level)
                .and_then(|c| compress_segment(&self.dir, o.index, c));
            if let Err(e) = done {
                // The plain segment stays: bigger, but nothing is lost.
                self.fail("compressing a segment", &e);
            }
        }
        self.apply_retention();
        self.counters
            .disk_bytes
            .store(dir_bytes(&self.dir), Ordering::Relaxed);
    }

    /// Deletes the oldest closed segments while the directory holds more
    /// than `retention_bytes`; the open segment is never deleted.
    fn apply_retention(&mut self) {
        let Ok(segs) = list_segments(&self.dir) else {
            return;
        };
        let open = self.open.as_ref().map(|o| o.index);
        let sized: Vec<(SegmentFile, u64)> = segs
            .into_iter()
            .map(|s| {
                let n = fs::metadata(&s.path).map(|m| m.len()).unwrap_or(0);
                (s, n)
            })
            .collect();
        let mut total: u64 = sized.iter().map(|(_, n)| n).sum();
        for (s, n) in &sized {
            if total <= self.cfg.retention_bytes {
                break;
            }
            if Some(s.index) == open {
                break;
            }
            match fs::remove_file(&s.path) {
                Ok(()) => {
                    total -= n;
                    self.counters.deleted.fetch_add(1, Ordering::Relaxed);
                    tracing::info!(segment = %s.path.display(), "recording: retention limit, oldest segment deleted");
                }
                Err(e) => {
                    self.fail("deleting an old segment", &e);
                    break;
                }
            }
        }
    }

    /// Flushes and closes the last segment (compressed like the others).
    pub fn finish(mut self) -> RecordStats {
        self.retry_at = None;
        self.rotate();
        self.counters.snapshot()
    }
}

/// The writer's compression context, made at `level` on first use.
fn compressor<'s>(
    slot: &'s mut Option<CCtx<'static>>,
    level: i32,
) -> std::io::Result<&'s mut CCtx<'static>> {
    let c = match slot.take() {
        Some(c) => c,
        None => {
            let mut c = CCtx::create();
            c.set_parameter(CParameter::CompressionLevel(level))
                .map_err(|code| std::io::Error::other(zstd::zstd_safe::get_error_name(code)))?;
            c
        }
    };
    Ok(slot.insert(c))
}

/// `N.jsonl` -> `N.jsonl.zst` via a temporary file, then deletes `N.jsonl`.
fn compress_segment(dir: &Path, index: u64, cctx: &mut CCtx<'static>) -> std::io::Result<()> {
    let plain = segment_path(dir, index, false);
    let zst = segment_path(dir, index, true);
    let tmp = zst.with_extension("zst.tmp");
    let result = (|| {
        let mut input = File::open(&plain)?;
        let out = File::create(&tmp)?;
        let mut enc = zstd::stream::write::Encoder::with_context(out, cctx);
        std::io::copy(&mut input, &mut enc)?;
        let out = enc.finish()?;
        out.sync_all()?;
        fs::rename(&tmp, &zst)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
        return result;
    }
    fs::remove_file(&plain)
}

/// How often a [`StreamRecorder`]'s thread takes the queued lines. Its
/// queue holds what arrives in that time (the agents' queues hold 65,536
/// lines: 20 ms of over three million lines a second).
pub const DRAIN_EVERY: Duration = Duration::from_millis(20);

/// What [`drain`] left in the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drained {
    /// Nothing: the thread may sleep.
    Empty,
    /// Lines still queued after `most` were written: drain again at once.
    More,
    /// The sender is gone and all it sent is written.
    Closed,
}

/// Writes the lines queued in `rx`, at most `most` of them, so that a
/// sender that never lets the queue empty still sees its lines flushed
/// between two calls.
fn drain<T: Serialize>(rx: &mpsc::Receiver<T>, w: &mut SegmentWriter, most: usize) -> Drained {
    for _ in 0..most {
        match rx.try_recv() {
            Ok(v) => w.write(&v),
            Err(mpsc::TryRecvError::Empty) => return Drained::Empty,
            Err(mpsc::TryRecvError::Disconnected) => return Drained::Closed,
        }
    }
    Drained::More
}

/// A [`SegmentWriter`] on its own thread behind a bounded queue: `record`
/// never blocks; a full queue counts the line as dropped.
pub struct StreamRecorder<T> {
    tx: Option<mpsc::SyncSender<T>>,
    counters: Arc<RecordCounters>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl<T: Serialize + Send + 'static> StreamRecorder<T> {
    /// Starts a new recording in `dir` with at most `queue` lines waiting.
    pub fn start(dir: &Path, cfg: SegmentConfig, queue: usize) -> std::io::Result<Self> {
        let mut w = SegmentWriter::create(dir, cfg)?;
        let counters = w.counters();
        let (tx, rx) = mpsc::sync_channel::<T>(queue);
        let every = Duration::from_millis(cfg.flush_ms);
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                let mut next_flush = Instant::now() + every;
                let mut left = Drained::Empty;
                while left != Drained::Closed {
                    if left == Drained::Empty {
                        std::thread::sleep(DRAIN_EVERY);
                    }
                    left = drain(&rx, &mut w, queue.max(1));
                    if Instant::now() >= next_flush {
                        w.flush();
                        next_flush = Instant::now() + every;
                    }
                }
                w.finish();
            })?;
        Ok(StreamRecorder {
            tx: Some(tx),
            counters,
            thread: Some(thread),
        })
    }

    /// Queues one line; never blocks.
    pub fn record(&self, v: T) {
        if let Some(tx) = &self.tx {
            if tx.try_send(v).is_err() {
                self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// The counters now.
    pub fn stats(&self) -> RecordStats {
        self.counters.snapshot()
    }

    /// Writes what is queued, closes the last segment, and returns the counts.
    pub fn finish(mut self) -> RecordStats {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        self.counters.snapshot()
    }
}

impl<T> Drop for StreamRecorder<T> {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A recording read back, with what was found wrong but not fatal.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording<T> {
    /// Every event, in order.
    pub events: Vec<T>,
    /// Segments read.
    pub segments: usize,
    /// Torn or damaged segment ends (`file: what`): a crash or a failed
    /// write lost the lines after this point in that segment.
    pub truncated: Vec<String>,
}

/// Reads a recording: a stream directory of segments (plain and `.zst`, in
/// order) or one file (plain or `.zst`). For compatibility, `X.jsonl` that
/// does not exist but has a directory `X/` reads that directory.
///
/// A torn last line of a segment, or a compressed segment cut short, is
/// reported in [`Recording::truncated`] (with a warning), not an error; a bad
/// line anywhere else is an error.
pub fn read_recording<T: DeserializeOwned>(path: &Path) -> Result<Recording<T>, ReadError> {
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |source| ReadError::Io { path: p, source }
    };
    let mut path = path.to_owned();
    if !path.exists() {
        if let Some(stem) = path.to_str().and_then(|s| s.strip_suffix(".jsonl")) {
            if Path::new(stem).is_dir() {
                path = PathBuf::from(stem);
            }
        }
    }
    let files: Vec<(PathBuf, bool)> = if path.is_dir() {
        list_segments(&path)
            .map_err(io(&path))?
            .into_iter()
            .map(|s| (s.path, s.compressed))
            .collect()
    } else {
        let compressed = path.extension().is_some_and(|e| e == "zst");
        vec![(path.clone(), compressed)]
    };
    let mut rec = Recording {
        events: Vec::new(),
        segments: files.len(),
        truncated: Vec::new(),
    };
    for (listed, compressed) in &files {
        let Some((p, f, compressed)) = open_segment(listed, *compressed)? else {
            rec.truncated
                .push(format!("{}: deleted while reading", listed.display()));
            continue;
        };
        let reader: Box<dyn Read> = if compressed {
            Box::new(zstd::stream::read::Decoder::new(f).map_err(io(&p))?)
        } else {
            Box::new(f)
        };
        read_segment(&p, BufReader::new(reader), &mut rec)?;
    }
    for t in &rec.truncated {
        tracing::warn!("recording truncated: {t}");
    }
    Ok(rec)
}

/// Opens a listed segment. A live writer may compress it (plain -> `.zst`)
/// or retire it (retention) between the listing and the open: then the
/// `.zst` is read instead, or `None` says the segment is gone.
fn open_segment(p: &Path, compressed: bool) -> Result<Option<(PathBuf, File, bool)>, ReadError> {
    let err = |p: &Path, source| ReadError::Io {
        path: p.display().to_string(),
        source,
    };
    let gone = |e: &std::io::Error| e.kind() == std::io::ErrorKind::NotFound;
    match File::open(p) {
        Ok(f) => Ok(Some((p.to_owned(), f, compressed))),
        Err(e) if gone(&e) && !compressed => {
            let zst = PathBuf::from(format!("{}.zst", p.display()));
            match File::open(&zst) {
                Ok(f) => Ok(Some((zst, f, true))),
                Err(e) if gone(&e) => Ok(None),
                Err(e) => Err(err(&zst, e)),
            }
        }
        Err(e) if gone(&e) => Ok(None),
        Err(e) => Err(err(p, e)),
    }
}

fn read_segment<T: DeserializeOwned>(
    p: &Path,
    r: impl BufRead,
    rec: &mut Recording<T>,
) -> Result<(), ReadError> {
    let name = p.display().to_string();
    let mut lines = Vec::new();
    for line in r.split(b'\n') {
        match line {
            Ok(l) => lines.push(l),
            Err(e) => {
                // A compressed segment cut short: what decoded is kept.
                rec.truncated.push(format!(
                    "{name}: unreadable after line {}: {e}",
                    lines.len()
                ));
                break;
            }
        }
    }
    let n = lines.len();
    for (i, line) in lines.iter().enumerate() {
        if line.iter().all(|b| b.is_ascii_whitespace()) {
            continue;
        }
        match serde_json::from_slice(line) {
            Ok(v) => rec.events.push(v),
            Err(e) if i + 1 == n && e.is_eof() => {
                rec.truncated
                    .push(format!("{name}:{}: torn last line skipped", i + 1));
            }
            Err(e) => {
                return Err(ReadError::Line {
                    path: name,
                    line: i + 1,
                    message: e.to_string(),
                })
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("segments-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Ev {
        n: u64,
        pad: String,
    }

    /// The numbers of the events recorded in `d`, in order.
    fn numbers(d: &Path) -> Vec<u64> {
        read_recording::<Ev>(d)
            .unwrap()
            .events
            .iter()
            .map(|e| e.n)
            .collect()
    }

    fn ev(n: u64) -> Ev {
        Ev {
            n,
            pad: "x".repeat(40),
        }
    }

    fn small(compress: bool) -> SegmentConfig {
        SegmentConfig {
            segment_bytes: 1000,
            segment_seconds: 3600,
            retention_bytes: 1 << 30,
            compress,
            compress_level: 3,
            flush_ms: 1000,
        }
    }

    #[test]
    fn many_segments_read_back_as_one_recording_in_order() {
        for compress in [false, true] {
            let d = tmpdir(&format!("order-{compress}"));
            let mut w = SegmentWriter::create(&d, small(compress)).unwrap();
            for n in 0..500 {
                w.write(&ev(n));
            }
            let st = w.finish();
            assert!(st.segments >= 10, "{st:?}");
            assert_eq!((st.written, st.dropped, st.errors), (500, 0, 0));
            let segs = list_segments(&d).unwrap();
            assert!(segs.iter().all(|s| s.compressed == compress), "{segs:?}");
            let rec: Recording<Ev> = read_recording(&d).unwrap();
            assert_eq!(rec.events, (0..500).map(ev).collect::<Vec<_>>());
            assert!(rec.truncated.is_empty());
            assert_eq!(rec.segments, segs.len());
        }
    }

    #[test]
    fn the_compression_context_is_kept_with_its_tables_from_segment_to_segment() {
        let d = tmpdir("one-context");
        let mut w = SegmentWriter::create(&d, small(true)).unwrap();
        assert!(
            w.compressor.is_none(),
            "a context before any segment closed"
        );
        let mut sizes = Vec::new();
        for n in 0..200 {
            w.write(&ev(n));
            sizes.push(w.compressor.as_ref().map(|c| c.sizeof()));
        }
        let kept: Vec<usize> = sizes
            .iter()
            .skip_while(|s| s.is_none())
            .map(|s| s.unwrap_or(0))
            .collect();
        assert!(kept.len() > 100, "no segment closed early: {}", kept.len());
        assert!(
            kept[0] > 100_000,
            "the context holds no tables: {} bytes",
            kept[0]
        );
        assert!(
            kept.iter().all(|&s| s == kept[0]),
            "the context changed: {kept:?}"
        );
        let st = w.finish();
        assert!(st.segments >= 5, "{st:?}");
        assert_eq!(numbers(&d), (0..200).collect::<Vec<_>>());
    }

    #[test]
    fn compression_shrinks_json_lines() {
        let d = tmpdir("ratio");
        let cfg = SegmentConfig {
            segment_bytes: 1 << 20,
            ..small(true)
        };
        let mut w = SegmentWriter::create(&d, cfg).unwrap();
        for n in 0..20_000 {
            w.write(&ev(n));
        }
        let st = w.finish();
        let raw = 20_000 * (serde_json::to_vec(&ev(10_000)).unwrap().len() as u64 + 1);
        assert!(
            st.disk_bytes * 5 < raw,
            "{} on disk for {raw} raw",
            st.disk_bytes
        );
    }

    #[test]
    fn torn_last_segment_is_reported_not_fatal() {
        let d = tmpdir("torn");
        let mut w = SegmentWriter::create(&d, small(true)).unwrap();
        for n in 0..100 {
            w.write(&ev(n));
        }
        // A crash: the open segment ends mid-line.
        w.flush();
        let open = list_segments(&d)
            .unwrap()
            .into_iter()
            .find(|s| !s.compressed)
            .expect("an open plain segment");
        let mut f = fs::OpenOptions::new()
            .append(true)
            .open(&open.path)
            .unwrap();
        f.write_all(br#"{"n":100,"pad":"xx"#).unwrap();
        drop(f);
        std::mem::forget(w);
        let rec: Recording<Ev> = read_recording(&d).unwrap();
        assert_eq!(rec.events, (0..100).map(ev).collect::<Vec<_>>());
        assert_eq!(rec.truncated.len(), 1, "{:?}", rec.truncated);
        assert!(rec.truncated[0].contains("torn"), "{:?}", rec.truncated);
    }

    #[test]
    fn cut_compressed_segment_is_reported_not_fatal() {
        let d = tmpdir("cutzst");
        let mut w = SegmentWriter::create(&d, small(true)).unwrap();
        for n in 0..100 {
            w.write(&ev(n));
        }
        w.finish();
        let last = list_segments(&d).unwrap().pop().unwrap();
        let b = fs::read(&last.path).unwrap();
        fs::write(&last.path, &b[..b.len() / 2]).unwrap();
        let rec: Recording<Ev> = read_recording(&d).unwrap();
        assert!(!rec.truncated.is_empty());
        // Everything before the cut segment is there, in order.
        assert!(rec.events.len() >= 80, "{}", rec.events.len());
        assert!(rec.events.iter().enumerate().all(|(i, e)| e.n == i as u64));
    }

    #[test]
    fn bad_line_inside_is_an_error() {
        let d = tmpdir("bad");
        fs::write(
            d.join("000000.jsonl"),
            b"{\"n\":0,\"pad\":\"\"}\nnot json\n{\"n\":1,\"pad\":\"\"}\n",
        )
        .unwrap();
        assert!(matches!(
            read_recording::<Ev>(&d),
            Err(ReadError::Line { line: 2, .. })
        ));
    }

    #[test]
    fn retention_deletes_oldest_segments_only() {
        let d = tmpdir("retain");
        let cfg = SegmentConfig {
            retention_bytes: 3000,
            ..small(false)
        };
        let mut w = SegmentWriter::create(&d, cfg).unwrap();
        for n in 0..1000 {
            w.write(&ev(n));
        }
        let st = w.finish();
        assert!(st.deleted > 0, "{st:?}");
        assert!(st.disk_bytes <= 3000, "{st:?}");
        let rec: Recording<Ev> = read_recording(&d).unwrap();
        // What is left is the newest, contiguous tail.
        let first = rec.events[0].n;
        assert!(first > 0);
        assert_eq!(rec.events, (first..1000).map(ev).collect::<Vec<_>>());
        let segs = list_segments(&d).unwrap();
        assert_eq!(segs.last().unwrap().index, st.segments - 1);
        let idx: Vec<u64> = segs.iter().map(|s| s.index).collect();
        assert!(idx.windows(2).all(|w| w[1] == w[0] + 1), "{idx:?}");
    }

    #[test]
    fn compressed_duplicate_hides_plain() {
        let d = tmpdir("dup");
        let mut w = SegmentWriter::create(&d, small(true)).unwrap();
        for n in 0..10 {
            w.write(&ev(n));
        }
        w.finish();
        // The crash window: the plain file still next to its .zst.
        let z = list_segments(&d).unwrap().pop().unwrap();
        let mut plain = Vec::new();
        zstd::stream::read::Decoder::new(File::open(&z.path).unwrap())
            .unwrap()
            .read_to_end(&mut plain)
            .unwrap();
        fs::write(segment_path(&d, z.index, false), plain).unwrap();
        let rec: Recording<Ev> = read_recording(&d).unwrap();
        assert_eq!(rec.events.len(), 10);
    }

    #[test]
    fn single_files_and_legacy_name() {
        let d = tmpdir("single");
        let f = d.join("inputs.jsonl");
        fs::write(&f, b"{\"n\":7,\"pad\":\"\"}\n").unwrap();
        assert_eq!(read_recording::<Ev>(&f).unwrap().events.len(), 1);
        let z = d.join("x.jsonl.zst");
        fs::write(
            &z,
            zstd::encode_all(&b"{\"n\":8,\"pad\":\"\"}\n"[..], 3).unwrap(),
        )
        .unwrap();
        assert_eq!(read_recording::<Ev>(&z).unwrap().events[0].n, 8);
        let s = d.join("decisions");
        let mut w = SegmentWriter::create(&s, small(true)).unwrap();
        w.write(&ev(1));
        w.finish();
        let legacy = d.join("decisions.jsonl");
        assert_eq!(read_recording::<Ev>(&legacy).unwrap().events, vec![ev(1)]);
    }

    #[test]
    fn recorder_thread_flushes_within_a_second() {
        let d = tmpdir("thread");
        let r = StreamRecorder::<Ev>::start(&d, SegmentConfig::default(), 16).unwrap();
        r.record(ev(1));
        let t0 = Instant::now();
        loop {
            let rec: Recording<Ev> = read_recording(&d).unwrap();
            if rec.events.len() == 1 {
                break;
            }
            assert!(t0.elapsed() < Duration::from_millis(1500), "not flushed");
            std::thread::sleep(Duration::from_millis(20));
        }
        let st = r.finish();
        assert_eq!((st.written, st.dropped), (1, 0));
    }

    /// A burst that fills the queue between two drains is written whole
    /// and in order, and what is queued when the recorder finishes is
    /// written before it returns.
    #[test]
    fn recorder_writes_a_full_queue_and_what_is_left_at_finish() {
        let d = tmpdir("burst");
        let r = StreamRecorder::<Ev>::start(&d, SegmentConfig::default(), 500).unwrap();
        for n in 0..500 {
            r.record(ev(n));
        }
        std::thread::sleep(DRAIN_EVERY * 3);
        for n in 500..800 {
            r.record(ev(n));
        }
        let st = r.finish();
        assert_eq!((st.written, st.dropped), (800, 0));
        assert_eq!(numbers(&d), (0..800).collect::<Vec<u64>>());
    }

    /// A drain writes at most its share and says what it left: more lines,
    /// none, or a closed queue once the sender is gone and all is written.
    #[test]
    fn a_drain_writes_at_most_its_share_and_says_what_is_left() {
        let d = tmpdir("drain");
        let mut w = SegmentWriter::create(&d, SegmentConfig::default()).unwrap();
        let (tx, rx) = mpsc::sync_channel::<Ev>(16);
        for n in 0..10 {
            tx.send(ev(n)).unwrap();
        }
        assert_eq!(drain(&rx, &mut w, 4), Drained::More);
        assert_eq!(w.counters().snapshot().written, 4);
        assert_eq!(drain(&rx, &mut w, 4), Drained::More);
        assert_eq!(drain(&rx, &mut w, 4), Drained::Empty);
        tx.send(ev(10)).unwrap();
        drop(tx);
        assert_eq!(drain(&rx, &mut w, 4), Drained::Closed);
        let st = w.finish();
        assert_eq!((st.written, st.dropped), (11, 0));
        assert_eq!(numbers(&d), (0..11).collect::<Vec<u64>>());
    }

    /// The races of a reader beside a live writer: a listed plain segment
    /// compressed before it is opened is read from its `.zst`; one retired
    /// meanwhile is reported, not an error.
    #[test]
    fn segments_compressed_or_retired_while_reading() {
        let d = tmpdir("race");
        let plain = d.join("000000.jsonl");
        fs::write(&plain, b"{\"n\":1,\"pad\":\"\"}\n").unwrap();
        fs::write(
            d.join("000000.jsonl.zst"),
            zstd::encode_all(&b"{\"n\":1,\"pad\":\"\"}\n"[..], 3).unwrap(),
        )
        .unwrap();
        fs::remove_file(&plain).unwrap();
        let (p, _, compressed) = open_segment(&plain, false).unwrap().unwrap();
        assert!(compressed && p.ends_with("000000.jsonl.zst"));
        assert!(open_segment(&d.join("000001.jsonl"), false)
            .unwrap()
            .is_none());
        assert!(open_segment(&d.join("000001.jsonl.zst"), true)
            .unwrap()
            .is_none());
    }

    #[test]
    fn validate_refuses_nonsense() {
        assert!(SegmentConfig::default().validate().is_ok());
        let bad = SegmentConfig {
            retention_bytes: 10,
            ..SegmentConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}
