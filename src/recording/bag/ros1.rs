//! ROS 1 bags (format 2.0) through the `rosbag` crate: chunks uncompressed, bz2 or lz4.
//! Topics and types come from the connection records (in the chunks and the index section),
//! message counts from one pass over the chunks.

use super::messages::Encoding;
use super::{MessageSink, TopicInfo};
use crate::error::{Error, Result};
use rosbag::{ChunkRecord, IndexRecord, MessageRecord, RosBag};
use std::collections::BTreeMap;
use std::path::Path;

fn damaged(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::input(
        path,
        "the bag's records",
        format!(
            "cannot be read ({e}): the bag is truncated, damaged, or its chunks use a \
                 compression other than none, bz2 and lz4"
        ),
    )
}

/// Opens a bag after checking that its index lies inside the file (the crate slices the file at
/// the index position without a check, so a truncated bag would panic there).
fn open(path: &Path) -> Result<RosBag> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let index_pos =
        header_index_pos(&bytes).ok_or_else(|| damaged(path, "no bag header record"))?;
    if index_pos == 0 {
        return Err(Error::input(
            path,
            "the bag header",
            "index_pos is 0: the recording was not closed (run `rosbag reindex` on it)",
        ));
    }
    if index_pos > bytes.len() as u64 {
        return Err(Error::input(
            path,
            "the bag header",
            format!(
                "the index starts at byte {index_pos} but the file has {} bytes: the bag is \
                 truncated (`rosbag reindex` may recover the part written)",
                bytes.len()
            ),
        ));
    }
    RosBag::new(path).map_err(|e| damaged(path, e))
}

/// `index_pos` of the bag header record (the first record after the 13-byte version line).
fn header_index_pos(bytes: &[u8]) -> Option<u64> {
    let u32_at = |p: usize| {
        bytes
            .get(p..p + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize)
    };
    let header_len = u32_at(13)?;
    let header = bytes.get(17..17 + header_len)?;
    let mut p = 0;
    while p + 4 <= header.len() {
        let len = u32::from_le_bytes(header[p..p + 4].try_into().ok()?) as usize;
        let field = header.get(p + 4..p + 4 + len)?;
        if let Some(v) = field.strip_prefix(b"index_pos=") {
            return Some(u64::from_le_bytes(v.try_into().ok()?));
        }
        p += 4 + len;
    }
    None
}

struct Conn {
    topic: String,
    msg_type: String,
}

/// Connections by id, from the index section and the chunks.
fn connections(path: &Path, bag: &RosBag) -> Result<BTreeMap<u32, Conn>> {
    let mut conns = BTreeMap::new();
    for rec in bag.index_records() {
        if let IndexRecord::Connection(c) = rec.map_err(|e| damaged(path, e))? {
            conns.insert(
                c.id,
                Conn {
                    topic: c.topic.to_string(),
                    msg_type: c.tp.to_string(),
                },
            );
        }
    }
    Ok(conns)
}

pub(super) fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let bag = open(path)?;
    let mut conns = connections(path, &bag)?;
    let mut counts: BTreeMap<u32, u64> = BTreeMap::new();
    for rec in bag.chunk_records() {
        if let ChunkRecord::Chunk(chunk) = rec.map_err(|e| damaged(path, e))? {
            for m in chunk.messages() {
                match m.map_err(|e| damaged(path, e))? {
                    MessageRecord::MessageData(d) => *counts.entry(d.conn_id).or_default() += 1,
                    MessageRecord::Connection(c) => {
                        conns.entry(c.id).or_insert(Conn {
                            topic: c.topic.to_string(),
                            msg_type: c.tp.to_string(),
                        });
                    }
                }
            }
        }
    }
    // Several connections may share a topic (several publishers): one entry per topic.
    let mut by_topic: BTreeMap<String, TopicInfo> = BTreeMap::new();
    for (id, c) in conns {
        let n = counts.get(&id).copied().unwrap_or(0);
        by_topic
            .entry(c.topic.clone())
            .or_insert(TopicInfo {
                name: c.topic,
                msg_type: c.msg_type,
                count: 0,
                encoding: Encoding::Ros1,
            })
            .count += n;
    }
    Ok(by_topic.into_values().collect())
}

pub(super) fn for_each(path: &Path, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
    let bag = open(path)?;
    let mut conn_topic: BTreeMap<u32, Option<usize>> = connections(path, &bag)?
        .into_iter()
        .map(|(id, c)| (id, wanted.iter().position(|w| *w == c.topic)))
        .collect();
    for rec in bag.chunk_records() {
        let ChunkRecord::Chunk(chunk) = rec.map_err(|e| damaged(path, e))? else {
            continue;
        };
        for m in chunk.messages() {
            match m.map_err(|e| damaged(path, e))? {
                MessageRecord::Connection(c) => {
                    conn_topic
                        .entry(c.id)
                        .or_insert_with(|| wanted.iter().position(|w| *w == c.topic));
                }
                MessageRecord::MessageData(d) => {
                    if let Some(Some(k)) = conn_topic.get(&d.conn_id) {
                        sink(*k, d.time, d.data)?;
                    }
                }
            }
        }
    }
    Ok(())
}
