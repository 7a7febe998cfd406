//! MCAP files through the `mcap` crate (chunks uncompressed, zstd or lz4), memory-mapped and
//! read in one linear pass. Messages may be CDR (ROS 2) or ROS 1 serialised, per channel.

use super::messages::Encoding;
use super::{MessageSink, TopicInfo};
use crate::error::{Error, Result};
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

pub(super) fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let bytes = map(path)?;
    let mut stream = mcap::read::RawMessageStream::new(&bytes).map_err(|e| damaged(path, e))?;
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    for m in stream.by_ref() {
        let m = m.map_err(|e| damaged(path, e))?;
        *counts.entry(m.header.channel_id).or_default() += 1;
    }
    // Channels with messages as the data section declared them; channels without messages
    // are known only from the summary section (when the file has one).
    let mut channels: BTreeMap<u16, (String, String, String)> = BTreeMap::new();
    let describe = |c: &mcap::Channel<'_>| {
        let msg_type = c
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        (c.topic.clone(), msg_type, c.message_encoding.clone())
    };
    if let Ok(Some(summary)) = mcap::read::Summary::read(&bytes) {
        for (id, c) in &summary.channels {
            channels.insert(*id, describe(c));
        }
    }
    for id in counts.keys() {
        if let Some(c) = stream.get_channel(*id) {
            channels.insert(*id, describe(&c));
        }
    }
    let mut by_topic: BTreeMap<String, TopicInfo> = BTreeMap::new();
    for (id, (topic, msg_type, message_encoding)) in channels {
        let encoding = encoding(path, &topic, &message_encoding).unwrap_or(Encoding::Cdr);
        by_topic
            .entry(topic.clone())
            .or_insert(TopicInfo {
                name: topic,
                msg_type,
                count: 0,
                encoding,
            })
            .count += counts.get(&id).copied().unwrap_or(0);
    }
    Ok(by_topic.into_values().collect())
}

pub(super) fn for_each(path: &Path, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
    let bytes = map(path)?;
    let mut stream = mcap::read::RawMessageStream::new(&bytes).map_err(|e| damaged(path, e))?;
    // Channel id → the wanted topic it carries (resolved once per channel).
    let mut route: Vec<Option<Option<usize>>> = vec![None; u16::MAX as usize + 1];
    while let Some(m) = stream.next() {
        let m = m.map_err(|e| damaged(path, e))?;
        let id = m.header.channel_id as usize;
        let k = match route[id] {
            Some(k) => k,
            None => {
                let ch = stream
                    .get_channel(m.header.channel_id)
                    .ok_or_else(|| damaged(path, format!("a message on unknown channel {id}")))?;
                let k = wanted.iter().position(|w| *w == ch.topic);
                if k.is_some() {
                    encoding(path, &ch.topic, &ch.message_encoding)?;
                }
                route[id] = Some(k);
                k
            }
        };
        if let Some(k) = k {
            sink(k, m.header.log_time, &m.data)?;
        }
    }
    Ok(())
}
