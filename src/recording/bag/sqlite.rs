//! rosbag2's SQLite storage (`.db3`) through `rusqlite`, opened read-only: the `topics` table
//! (id, name, type, serialization_format) and the `messages` table (topic_id, timestamp, data),
//! read in timestamp order.

use super::messages::Encoding;
use super::{MessageSink, TopicInfo};
use crate::error::{Error, Result};
use rusqlite::{Connection, OpenFlags};
use std::path::Path;

fn damaged(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::input(
        path,
        "the rosbag2 SQLite tables",
        format!("cannot be read ({e}): the file is truncated, damaged or not a rosbag2 database"),
    )
}

fn open(path: &Path) -> Result<Connection> {
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| damaged(path, e))
}

fn encoding(format: &str) -> Encoding {
    if format == "ros1" {
        Encoding::Ros1
    } else {
        Encoding::Cdr
    }
}

pub(super) fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let db = open(path)?;
    let mut q = db
        .prepare(
            "SELECT t.name, t.type, t.serialization_format, \
             (SELECT COUNT(*) FROM messages m WHERE m.topic_id = t.id) \
             FROM topics t ORDER BY t.name",
        )
        .map_err(|e| damaged(path, e))?;
    let rows = q
        .query_map([], |r| {
            Ok(TopicInfo {
                name: r.get(0)?,
                msg_type: r.get(1)?,
                encoding: encoding(&r.get::<_, String>(2)?),
                count: r.get::<_, i64>(3)? as u64,
            })
        })
        .map_err(|e| damaged(path, e))?;
    rows.collect::<rusqlite::Result<Vec<_>>>()
        .map_err(|e| damaged(path, e))
}

pub(super) fn for_each(path: &Path, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
    let db = open(path)?;
    let mut ids = Vec::new();
    {
        let mut q = db
            .prepare("SELECT id, name FROM topics")
            .map_err(|e| damaged(path, e))?;
        let mut rows = q.query([]).map_err(|e| damaged(path, e))?;
        while let Some(r) = rows.next().map_err(|e| damaged(path, e))? {
            let name: String = r.get(1).map_err(|e| damaged(path, e))?;
            if let Some(k) = wanted.iter().position(|w| *w == name) {
                ids.push((r.get::<_, i64>(0).map_err(|e| damaged(path, e))?, k));
            }
        }
    }
    let mut q = db
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(|e| damaged(path, e))?;
    let mut rows = q.query([]).map_err(|e| damaged(path, e))?;
    while let Some(r) = rows.next().map_err(|e| damaged(path, e))? {
        let id: i64 = r.get(0).map_err(|e| damaged(path, e))?;
        let Some(&(_, k)) = ids.iter().find(|(i, _)| *i == id) else {
            continue;
        };
        let t: i64 = r.get(1).map_err(|e| damaged(path, e))?;
        let data = r
            .get_ref(2)
            .and_then(|v| v.as_blob().map_err(Into::into))
            .map_err(|e| damaged(path, e))?;
        sink(k, t.max(0) as u64, data)?;
    }
    Ok(())
}
