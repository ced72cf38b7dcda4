//! One MCAP storage file as a stream of messages with bounded memory.
//!
//! A plain file with a summary is read through its chunk indexes
//! (`mcap::sans_io::IndexedReader`): chunk by chunk, in log-time order,
//! holding only the chunks whose time ranges overlap. A file without chunk
//! indexes, or a file-compressed `.mcap.zstd` (one zstd stream, not
//! seekable), is read front to back (`mcap::sans_io::LinearReader`), in
//! file order. Either way chunks are decompressed (zstd, lz4) one at a
//! time and no record longer than [`RECORD_LIMIT`] is loaded.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use mcap::sans_io::indexed_reader::{IndexedReadEvent, IndexedReader, IndexedReaderOptions};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader};

use super::{absolute, BagError, BagMessage, Shared};

/// The longest record (chunk, compressed or not) loaded: 512 MiB.
pub const RECORD_LIMIT: usize = 512 << 20;

/// What a channel's messages are.
struct Channel {
    topic: String,
    ros_type: String,
    cdr: bool,
}

impl Channel {
    fn new(topic: &str, schema_name: Option<&str>, encoding: &str) -> Self {
        Channel {
            topic: absolute(topic),
            ros_type: schema_name.unwrap_or_default().to_owned(),
            cdr: encoding == "cdr",
        }
    }
}

enum Reader {
    Indexed {
        file: File,
        reader: IndexedReader,
        buf: Vec<u8>,
    },
    Linear {
        input: Box<dyn Read + Send>,
        reader: LinearReader,
        schemas: HashMap<u16, String>,
    },
}

/// An open MCAP file.
pub struct McapStream {
    path: PathBuf,
    channels: HashMap<u16, Channel>,
    reader: Reader,
}

/// The file's summary (channels, chunk indexes), if it has one.
fn summary(file: &mut File) -> mcap::McapResult<Option<mcap::Summary>> {
    let mut reader = SummaryReader::new();
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(need) => {
                let n = file.read(reader.insert(need))?;
                reader.notify_read(n);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

impl McapStream {
    /// Opens `path` (a zstd stream of an MCAP if `file_zstd`).
    pub fn open(path: &Path, file_zstd: bool) -> Result<Self, BagError> {
        let io = |source| BagError::Io {
            path: path.to_owned(),
            source,
        };
        let err = |e: mcap::McapError| mcap_error(path, e);
        let mut file = File::open(path).map_err(io)?;
        let linear = |input: Box<dyn Read + Send>| Reader::Linear {
            input,
            reader: LinearReader::new_with_options(
                LinearReaderOptions::default().with_record_length_limit(RECORD_LIMIT),
            ),
            schemas: HashMap::new(),
        };
        if file_zstd {
            let input = zstd::stream::read::Decoder::new(file).map_err(io)?;
            return Ok(Self::new(path, HashMap::new(), linear(Box::new(input))));
        }
        let summary = summary(&mut file).map_err(err)?;
        match summary {
            Some(s) if !s.chunk_indexes.is_empty() => {
                let channels = s
                    .channels
                    .iter()
                    .map(|(id, c)| {
                        let schema = c.schema.as_ref().map(|s| s.name.as_str());
                        (*id, Channel::new(&c.topic, schema, &c.message_encoding))
                    })
                    .collect();
                let reader = IndexedReader::new_with_options(
                    &s,
                    IndexedReaderOptions::new().with_record_length_limit(RECORD_LIMIT),
                )
                .map_err(err)?;
                let reader = Reader::Indexed {
                    file,
                    reader,
                    buf: Vec::new(),
                };
                Ok(Self::new(path, channels, reader))
            }
            _ => {
                file.seek(SeekFrom::Start(0)).map_err(io)?;
                let input = BufReader::with_capacity(1 << 20, file);
                Ok(Self::new(path, HashMap::new(), linear(Box::new(input))))
            }
        }
    }

    fn new(path: &Path, channels: HashMap<u16, Channel>, reader: Reader) -> Self {
        McapStream {
            path: path.to_owned(),
            channels,
            reader,
        }
    }

    /// The next CDR message, `None` at the end.
    pub fn next_message(&mut self, shared: &mut Shared) -> Option<Result<BagMessage, BagError>> {
        let McapStream {
            path,
            channels,
            reader,
        } = self;
        let r = match reader {
            Reader::Indexed { file, reader, buf } => {
                next_indexed(path, channels, file, reader, buf, shared)
            }
            Reader::Linear {
                input,
                reader,
                schemas,
            } => next_linear(path, channels, input, reader, schemas, shared),
        };
        r.transpose()
    }
}

/// The message of `channel_id`, or `None` (counted) if it is not CDR.
fn message(
    path: &Path,
    channels: &HashMap<u16, Channel>,
    channel_id: u16,
    log_time: u64,
    data: &[u8],
    shared: &mut Shared,
) -> Result<Option<BagMessage>, BagError> {
    let Some(c) = channels.get(&channel_id) else {
        return Err(BagError::Mcap {
            path: path.to_owned(),
            message: format!("message on unknown channel {channel_id}"),
        });
    };
    if !c.cdr {
        shared.counters.not_cdr += 1;
        return Ok(None);
    }
    Ok(Some(BagMessage {
        topic: c.topic.clone(),
        ros_type: c.ros_type.clone(),
        time_ns: i64::try_from(log_time).unwrap_or(i64::MAX),
        data: shared.buffer(data),
    }))
}

fn next_indexed(
    path: &Path,
    channels: &HashMap<u16, Channel>,
    file: &mut File,
    reader: &mut IndexedReader,
    buf: &mut Vec<u8>,
    shared: &mut Shared,
) -> Result<Option<BagMessage>, BagError> {
    loop {
        match reader.next_event() {
            None => return Ok(None),
            Some(Err(e)) => return Err(mcap_error(path, e)),
            Some(Ok(IndexedReadEvent::ReadChunkRequest { offset, length })) => {
                read_at(file, offset, length, buf).map_err(|source| BagError::Io {
                    path: path.to_owned(),
                    source,
                })?;
                reader
                    .insert_chunk_record_data(offset, buf)
                    .map_err(|e| mcap_error(path, e))?;
            }
            Some(Ok(IndexedReadEvent::Message { header, data })) => {
                let m = message(
                    path,
                    channels,
                    header.channel_id,
                    header.log_time,
                    data,
                    shared,
                )?;
                if m.is_some() {
                    return Ok(m);
                }
            }
        }
    }
}

fn next_linear(
    path: &Path,
    channels: &mut HashMap<u16, Channel>,
    input: &mut Box<dyn Read + Send>,
    reader: &mut LinearReader,
    schemas: &mut HashMap<u16, String>,
    shared: &mut Shared,
) -> Result<Option<BagMessage>, BagError> {
    use mcap::records::Record;
    loop {
        match reader.next_event() {
            None => return Ok(None),
            Some(Err(e)) => return Err(mcap_error(path, e)),
            Some(Ok(LinearReadEvent::ReadRequest(need))) => {
                let n = input
                    .read(reader.insert(need))
                    .map_err(|source| BagError::Io {
                        path: path.to_owned(),
                        source,
                    })?;
                reader.notify_read(n);
            }
            Some(Ok(LinearReadEvent::Record { opcode, data })) => {
                match mcap::parse_record(opcode, data).map_err(|e| mcap_error(path, e))? {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, header.name);
                    }
                    Record::Channel(c) => {
                        let schema = schemas.get(&c.schema_id).map(String::as_str);
                        channels.insert(c.id, Channel::new(&c.topic, schema, &c.message_encoding));
                    }
                    Record::Message { header, data } => {
                        let m = message(
                            path,
                            channels,
                            header.channel_id,
                            header.log_time,
                            &data,
                            shared,
                        )?;
                        if m.is_some() {
                            return Ok(m);
                        }
                    }
                    _ => {}
                }
            }
        }
    }
}

fn mcap_error(path: &Path, e: mcap::McapError) -> BagError {
    BagError::Mcap {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Reads `length` bytes at `offset` of `file` into `buf`.
fn read_at(file: &mut File, offset: u64, length: usize, buf: &mut Vec<u8>) -> std::io::Result<()> {
    file.seek(SeekFrom::Start(offset))?;
    buf.resize(length, 0);
    file.read_exact(buf)
}
