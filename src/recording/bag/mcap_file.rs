//! MCAP files through the `mcap` crate (chunks uncompressed, zstd or lz4), memory-mapped and
//! read in one linear pass by its sans-I/O reader. Messages may be CDR (ROS 2) or ROS 1
//! serialised, per channel.
//!
//! The crate's own iterators are not used: they set no record-length limit inside chunks, so a
//! damaged length field in a chunk makes them reserve exabytes and abort the process (found by
//! `damaged_bags_never_panic`). Driving the reader here sets the limit to the largest chunk,
//! and messages reach the sink without a copy. Topics and counts come from the summary section
//! when the file has one (no chunk is decompressed for them), else from a pass over the data.

use super::messages::Encoding;
use super::{MessageSink, TopicInfo};
use crate::error::{Error, Result};
use mcap::records::{Record, op};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::BTreeMap;
use std::path::Path;

fn damaged(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::input(
        path,
        "the MCAP records",
        format!(
            "cannot be read ({e}): the file is truncated or damaged, or its chunks use a \
             compression other than none, zstd and lz4"
        ),
    )
}

fn map(path: &Path) -> Result<memmap2::Mmap> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    // SAFETY: the file is only read; a bag being rewritten while locomap reads it is outside
    // what any reader can guard against (the crate's own examples map files the same way).
    unsafe { memmap2::Mmap::map(&f) }.map_err(|e| Error::io(path, e))
}

fn encoding(path: &Path, topic: &str, message_encoding: &str) -> Result<Encoding> {
    match message_encoding {
        "cdr" => Ok(Encoding::Cdr),
        "ros1" => Ok(Encoding::Ros1),
        other => Err(Error::input(
            path,
            format!("topic `{topic}`"),
            format!("message encoding {other:?} is not read (cdr or ros1)"),
        )),
    }
}

/// A channel as the file declares it.
struct Channel {
    topic: String,
    schema_id: u16,
    message_encoding: String,
}

/// What one pass over the data section saw.
#[derive(Default)]
struct Scan {
    channels: BTreeMap<u16, Channel>,
    schemas: BTreeMap<u16, String>,
}

impl Scan {
    fn msg_type(&self, c: &Channel) -> String {
        self.schemas.get(&c.schema_id).cloned().unwrap_or_default()
    }
}

/// The largest record a chunk of this file can hold: its largest chunk's uncompressed size
/// (refused when more than could be allocated), or the file's size.
fn record_limit(path: &Path, bytes: &[u8]) -> Result<usize> {
    let memory = crate::memory::available().unwrap_or(u64::MAX).min(1 << 36);
    let mut limit = bytes.len() as u64;
    let Ok(records) = mcap::read::LinearReader::new(bytes) else {
        return Ok(bytes.len()); // the pass below reports what is wrong with the file
    };
    for (k, rec) in records.enumerate() {
        let Ok(rec) = rec else { break };
        if let Record::Chunk { header, .. } = rec {
            if header.uncompressed_size > memory {
                return Err(Error::input(
                    path,
                    format!("record {}", k + 1),
                    format!(
                        "a chunk claims {} bytes uncompressed, more than could be held ({}): \
                         the file is damaged",
                        header.uncompressed_size,
                        crate::bytes::human(memory)
                    ),
                ));
            }
            limit = limit.max(header.uncompressed_size);
        }
    }
    Ok(limit as usize)
}

/// Receives (what the scan has seen so far, channel id, log time [ns], message bytes).
type OnMessage<'s> = dyn FnMut(&Scan, u16, u64, &[u8]) -> Result<()> + 's;

/// One pass over the data section: schemas and channels are collected, each message is given
/// to `on_message(scan, channel_id, log_time, data)`. Ends at the data end record (the summary
/// repeats what the data section declared).
fn scan(path: &Path, bytes: &[u8], on_message: &mut OnMessage) -> Result<Scan> {
    let limit = record_limit(path, bytes)?;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(limit),
    );
    let mut rest = bytes;
    let mut seen = Scan::default();
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| damaged(path, e))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => match opcode {
                op::MESSAGE => {
                    // Message header: channel id u16, sequence u32, log time u64, publish time u64.
                    if data.len() < 22 {
                        return Err(damaged(path, "a message record shorter than its header"));
                    }
                    let channel = u16::from_le_bytes([data[0], data[1]]);
                    let log_time = u64::from_le_bytes(data[6..14].try_into().expect("8 bytes"));
                    on_message(&seen, channel, log_time, &data[22..])?;
                }
                op::SCHEMA | op::CHANNEL => match mcap::parse_record(opcode, data) {
                    Ok(Record::Schema { header, .. }) => {
                        seen.schemas.insert(header.id, header.name);
                    }
                    Ok(Record::Channel(c)) => {
                        seen.channels.insert(
                            c.id,
                            Channel {
                                topic: c.topic,
                                schema_id: c.schema_id,
                                message_encoding: c.message_encoding,
                            },
                        );
                    }
                    Ok(_) => {}
                    Err(e) => return Err(damaged(path, e)),
                },
                op::DATA_END => break,
                _ => {}
            },
        }
    }
    Ok(seen)
}

/// The topics from the summary section's channels and statistics, without decompressing a
/// chunk; `None` when the file has no usable summary (then the data section is scanned).
fn topics_from_summary(path: &Path, bytes: &[u8]) -> Option<Vec<TopicInfo>> {
    let summary = mcap::Summary::read(bytes).ok()??;
    let stats = summary.stats.as_ref()?;
    if summary.channels.is_empty() {
        return None;
    }
    let mut by_topic: BTreeMap<String, TopicInfo> = BTreeMap::new();
    for (id, c) in &summary.channels {
        let encoding = encoding(path, &c.topic, &c.message_encoding).unwrap_or(Encoding::Cdr);
        let msg_type = c
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        by_topic
            .entry(c.topic.clone())
            .or_insert(TopicInfo {
                name: c.topic.clone(),
                msg_type,
                count: 0,
                encoding,
            })
            .count += stats.channel_message_counts.get(id).copied().unwrap_or(0);
    }
    Some(by_topic.into_values().collect())
}

pub(super) fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let bytes = map(path)?;
    if let Some(topics) = topics_from_summary(path, &bytes) {
        return Ok(topics);
    }
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let seen = scan(path, &bytes, &mut |_, channel, _, _| {
        *counts.entry(channel).or_default() += 1;
        Ok(())
    })?;
    let mut by_topic: BTreeMap<String, TopicInfo> = BTreeMap::new();
    for (id, c) in &seen.channels {
        let encoding = encoding(path, &c.topic, &c.message_encoding).unwrap_or(Encoding::Cdr);
        by_topic
            .entry(c.topic.clone())
            .or_insert(TopicInfo {
                name: c.topic.clone(),
                msg_type: seen.msg_type(c),
                count: 0,
                encoding,
            })
            .count += counts.get(id).copied().unwrap_or(0);
    }
    Ok(by_topic.into_values().collect())
}

pub(super) fn for_each(path: &Path, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
    let bytes = map(path)?;
    // Channel id → the wanted topic it carries (resolved once per channel).
    let mut route: Vec<Option<Option<usize>>> = vec![None; u16::MAX as usize + 1];
    scan(path, &bytes, &mut |seen, channel, log_time, data| {
        let k = match route[channel as usize] {
            Some(k) => k,
            None => {
                let c = seen.channels.get(&channel).ok_or_else(|| {
                    damaged(path, format!("a message on undeclared channel {channel}"))
                })?;
                let k = wanted.iter().position(|w| *w == c.topic);
                if k.is_some() {
                    encoding(path, &c.topic, &c.message_encoding)?;
                }
                route[channel as usize] = Some(k);
                k
            }
        };
        match k {
            Some(k) => sink(k, log_time, data),
            None => Ok(()),
        }
    })?;
    Ok(())
}
