//! What a recording holds up to its last complete record, for a file whose run never finished
//! (killed, out of memory, power lost): its complete chunks, read in order, and a whole MCAP
//! written from them.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::io::{Seek, Write};
use std::path::Path;

use mcap::records::Record;
use vswarm_output::AtomicFile;

use crate::error::RecordError;

/// Where a scan of a recording ended.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanEnd {
    /// Messages read.
    pub messages: u64,
    /// The latest message time read, s.
    pub last_time_s: Option<f64>,
    /// Whether the file ended as a finished recording does (its data end record was read).
    pub complete: bool,
    /// Why the scan stopped before the end, when it did: the truncated or damaged record.
    pub stopped_by: Option<String>,
}

/// Reads `bytes` record by record, chunks unpacked, handing each schema, channel, message,
/// metadata and attachment record to `visit`, and stops at the data end record or at the first
/// record that is cut off or damaged. An error from `visit` ends the scan with that error.
pub(crate) fn scan(
    bytes: &[u8],
    mut visit: impl FnMut(&Record<'_>) -> Result<(), String>,
) -> Result<ScanEnd, String> {
    let mut end = ScanEnd {
        messages: 0,
        last_time_s: None,
        complete: false,
        stopped_by: None,
    };
    let mut last_ns: Option<u64> = None;
    let mut take = |record: &Record<'_>, end: &mut ScanEnd| -> Result<(), String> {
        if let Record::Message { header, .. } = record {
            end.messages += 1;
            last_ns = Some(last_ns.map_or(header.log_time, |t| t.max(header.log_time)));
        }
        visit(record)
    };
    let Some(body) = bytes.strip_prefix(mcap::MAGIC) else {
        return Err("not an MCAP file: it does not start with MCAP's magic bytes".into());
    };
    for record in Records(body) {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                end.stopped_by = Some(e.to_string());
                break;
            }
        };
        match record {
            Record::Chunk { header, data } => {
                // A chunk is taken whole or not at all: its records are checked before any is
                // handed on.
                match chunk_records(&header, &data) {
                    Ok(records) => {
                        for r in &records {
                            take(r, &mut end)?;
                        }
                    }
                    Err(e) => {
                        end.stopped_by = Some(format!("damaged chunk: {e}"));
                        break;
                    }
                }
            }
            Record::DataEnd(_) | Record::Footer(_) => {
                end.complete = true;
                break;
            }
            Record::Schema { .. }
            | Record::Channel(_)
            | Record::Message { .. }
            | Record::Metadata(_)
            | Record::Attachment { .. } => take(&record, &mut end)?,
            _ => {}
        }
    }
    end.last_time_s = last_ns.map(|t| t as f64 / 1e9);
    Ok(end)
}

/// The largest uncompressed chunk believed: the twin's chunks hold about 1 MiB (one more
/// message at most, a camera frame of a few hundred kB).
const MAX_CHUNK_BYTES: u64 = 1 << 30;
/// The largest compression ratio believed (LZ4's format allows about 255).
const MAX_CHUNK_RATIO: u64 = 1024;

/// The records of a chunk, decompressed here rather than by the mcap crate's chunk reader: that
/// reader believes the chunk's declared size and its records' lengths and reserves as much
/// before reading, so one damaged length field aborts the process on an impossible allocation
/// (found by fuzzing `recording`). Here the declared size is checked against what is stored,
/// the decompressed bytes against the declared size, and each record's length against the
/// bytes there are.
fn chunk_records(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<Vec<Record<'static>>, String> {
    use std::io::Read;
    let declared = header.uncompressed_size;
    let stored = data.len() as u64;
    let limit = MAX_CHUNK_BYTES.min(
        stored
            .saturating_mul(MAX_CHUNK_RATIO)
            .saturating_add(1 << 20),
    );
    if declared > limit {
        return Err(format!(
            "it declares {declared} uncompressed bytes from {stored} stored"
        ));
    }
    let decompressed;
    let plain: &[u8] = match header.compression.as_str() {
        "" => data,
        "lz4" => {
            let mut out = Vec::with_capacity(declared as usize);
            lz4::Decoder::new(data)
                .and_then(|d| d.take(declared + 1).read_to_end(&mut out))
                .map_err(|e| format!("lz4: {e}"))?;
            decompressed = out;
            &decompressed
        }
        "zstd" => {
            decompressed = zstd::bulk::decompress(data, declared as usize)
                .map_err(|e| format!("zstd: {e}"))?;
            &decompressed
        }
        other => return Err(format!("unknown compression `{other}`")),
    };
    if plain.len() as u64 != declared {
        return Err(format!(
            "it declares {declared} uncompressed bytes and holds {}",
            plain.len()
        ));
    }
    Records(plain).map(|r| r.map(Record::into_owned)).collect()
}

/// The records in `bytes` (a file after its magic, or a chunk's contents), framed here: each
/// record's length is checked against the bytes left before the mcap crate parses its body, and
/// an attachment's body against its own header, on which that parser panics otherwise (found by
/// fuzzing `recording`: "slice index starts at 48 but ends at 45"). Ends at the first record that
/// is cut off or damaged, with its error.
struct Records<'a>(&'a [u8]);

impl<'a> Iterator for Records<'a> {
    type Item = Result<Record<'a>, String>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.0.is_empty() {
            return None;
        }
        let bytes = std::mem::take(&mut self.0);
        let (&op, rest) = bytes.split_first()?;
        let Some((length, rest)) = rest.split_first_chunk::<8>() else {
            return Some(Err(format!("record 0x{op:02x} cut off in its length")));
        };
        let length = u64::from_le_bytes(*length);
        if length > rest.len() as u64 {
            return Some(Err(format!(
                "record 0x{op:02x} of {length} bytes cut off after {}",
                rest.len()
            )));
        }
        let (body, rest) = rest.split_at(length as usize);
        if op == mcap::records::op::ATTACHMENT && !attachment_is_framed(body) {
            return Some(Err("an attachment shorter than its header".into()));
        }
        match mcap::read::parse_record(op, body) {
            Ok(record) => {
                self.0 = rest;
                Some(Ok(record))
            }
            Err(e) => Some(Err(format!("record 0x{op:02x}: {e}"))),
        }
    }
}

/// Whether an attachment record's body holds its header (two times, two strings, a data length)
/// and a CRC after it.
fn attachment_is_framed(body: &[u8]) -> bool {
    let mut at: usize = 16;
    for _ in 0..2 {
        let Some(n) = body.get(at..at + 4) else {
            return false;
        };
        let n = u32::from_le_bytes([n[0], n[1], n[2], n[3]]) as usize;
        at = match at.checked_add(4 + n) {
            Some(a) => a,
            None => return false,
        };
    }
    at.checked_add(8 + 4).is_some_and(|need| body.len() >= need)
}

/// What [`recover`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovery {
    /// Where the scan of the input ended.
    pub end: ScanEnd,
    /// Topics of the messages recovered.
    pub topics: BTreeSet<String>,
}

/// Rewrites the readable part of the recording at `input` as a whole MCAP at `output` (chunked,
/// LZ4, with its summary and statistics). Refused when `output` exists, unless `replace`; the
/// output appears only when complete.
pub fn recover(input: &Path, output: &Path, replace: bool) -> Result<Recovery, RecordError> {
    let bytes = std::fs::read(input)
        .map_err(|e| RecordError(format!("{}: cannot read: {e}", input.display())))?;
    if !replace {
        vswarm_output::refuse_existing(output).map_err(RecordError)?;
    }
    let file = AtomicFile::create(output).map_err(RecordError)?;
    let (recovery, file) = rewrite(&bytes, file)
        .map_err(|e| RecordError(format!("{} -> {}: {e}", input.display(), output.display())))?;
    file.finish().map_err(RecordError)?;
    Ok(recovery)
}

/// [`recover`] in memory: the whole recording's bytes.
pub fn recover_bytes(bytes: &[u8]) -> Result<(Recovery, Vec<u8>), String> {
    let (recovery, out) = rewrite(bytes, std::io::Cursor::new(Vec::new()))?;
    Ok((recovery, out.into_inner()))
}

/// Writes what [`scan`] reads from `bytes` to `out` as a whole MCAP.
fn rewrite<W: Write + Seek>(bytes: &[u8], out: W) -> Result<(Recovery, W), String> {
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Lz4))
        .compression_level(1)
        .compression_threads(0)
        .library(format!("vswarm-twin {} recover", env!("CARGO_PKG_VERSION")));
    let mut writer = mcap::Writer::with_options(out, options).map_err(|e| e.to_string())?;
    let mut rewrite = Rewrite::default();
    let end = scan(bytes, |record| rewrite.take(&mut writer, record))?;
    writer.finish().map_err(|e| format!("writing: {e}"))?;
    let topics = rewrite
        .used_channels
        .iter()
        .filter_map(|id| rewrite.channel_topics.get(id).cloned())
        .collect();
    Ok((Recovery { end, topics }, writer.into_inner()))
}

/// Schemas and channels already written, so that their repeats in later chunks are not.
#[derive(Default)]
struct Rewrite {
    schemas: HashSet<u16>,
    channels: HashSet<u16>,
    /// Channels that carried a message.
    used_channels: HashSet<u16>,
    channel_topics: HashMap<u16, String>,
}

impl Rewrite {
    fn take<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        record: &Record<'_>,
    ) -> Result<(), String> {
        let fail = |e: mcap::McapError| format!("rewriting: {e}");
        match record {
            Record::Schema { header, data } if self.schemas.insert(header.id) => {
                writer
                    .add_schema_with_id(header.id, &header.name, &header.encoding, data)
                    .map_err(fail)?;
            }
            Record::Channel(c) if self.channels.insert(c.id) => {
                writer
                    .add_channel_with_id(
                        c.id,
                        c.schema_id,
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .map_err(fail)?;
                self.channel_topics.insert(c.id, c.topic.clone());
            }
            Record::Message { header, data } => {
                writer.write_to_known_channel(header, data).map_err(fail)?;
                self.used_channels.insert(header.channel_id);
            }
            Record::Metadata(m) => writer.write_metadata(m).map_err(fail)?,
            Record::Attachment { header, data, .. } => writer
                .attach(&mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name.clone(),
                    media_type: header.media_type.clone(),
                    data: data.clone(),
                })
                .map_err(fail)?,
            _ => {}
        }
        Ok(())
    }
}
