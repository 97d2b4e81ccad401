//! rosbag2 sqlite3 storage (`.db3`): tables `topics(id, name, type,
//! serialization_format, ...)`, `messages(id, topic_id, timestamp, data)` and, from
//! rosbag2 iron on, `message_definitions(topic_type, encoding, encoded_message_definition, ...)`.
//! Opened read-only and immutable; messages are fetched in `id` (insertion) order in
//! batches so memory stays bounded.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};

use rusqlite::{params, Connection, OpenFlags};

use crate::ros::error::{Encoding, RosError};
use crate::ros::source::{unzstd, RawRef, Registry};

/// Rows fetched per query.
const BATCH: i64 = 2048;

/// One open `.db3` file.
pub(crate) struct SqliteFile {
    path: PathBuf,
    db: Connection,
    /// `topics.id` → registry index.
    topic_map: HashMap<i64, usize>,
    message_zstd: bool,
}

impl SqliteFile {
    pub fn open(path: &Path, reg: &mut Registry, message_zstd: bool) -> Result<Self, RosError> {
        let err = |e| RosError::Sqlite {
            path: path.into(),
            source: e,
        };
        let flags = OpenFlags::SQLITE_OPEN_READ_ONLY
            | OpenFlags::SQLITE_OPEN_URI
            | OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let db = Connection::open_with_flags(uri(path), flags).map_err(err)?;
        let definitions = read_definitions(&db);
        let mut topic_map = HashMap::new();
        {
            let mut stmt = db
                .prepare("SELECT id, name, type, serialization_format FROM topics")
                .map_err(err)?;
            let rows = stmt
                .query_map([], |r| {
                    Ok((
                        r.get::<_, i64>(0)?,
                        r.get::<_, String>(1)?,
                        r.get::<_, String>(2)?,
                        r.get::<_, String>(3)?,
                    ))
                })
                .map_err(err)?;
            for row in rows {
                let (id, name, type_name, format) = row.map_err(err)?;
                let encoding = (format == "cdr").then_some(Encoding::Cdr);
                let def = definitions.get(&type_name).map(String::as_str);
                topic_map.insert(id, reg.intern(&name, &type_name, encoding, def));
            }
        }
        Ok(Self {
            path: path.into(),
            db,
            topic_map,
            message_zstd,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn iter(&self) -> SqliteIter<'_> {
        SqliteIter {
            file: self,
            last_id: i64::MIN,
            batch: VecDeque::new(),
            body: Vec::new(),
            sql: None,
            done: false,
        }
    }

    /// Per registry index: (count, first log time ns, last log time ns).
    pub fn stats(&self, out: &mut HashMap<usize, (u64, u64, u64)>) -> Result<(), RosError> {
        let err = |e| RosError::Sqlite {
            path: self.path.clone(),
            source: e,
        };
        let mut stmt = self
            .db
            .prepare("SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id")
            .map_err(err)?;
        let rows = stmt
            .query_map([], |r| {
                Ok((
                    r.get::<_, i64>(0)?,
                    r.get::<_, i64>(1)?,
                    r.get::<_, i64>(2)?,
                    r.get::<_, i64>(3)?,
                ))
            })
            .map_err(err)?;
        for row in rows {
            let (topic_id, n, lo, hi) = row.map_err(err)?;
            let Some(&conn) = self.topic_map.get(&topic_id) else {
                continue;
            };
            let e = out.entry(conn).or_insert((0, u64::MAX, 0));
            e.0 += n.max(0) as u64;
            e.1 = e.1.min(lo.max(0) as u64);
            e.2 = e.2.max(hi.max(0) as u64);
        }
        Ok(())
    }
}

/// `file:` URI with `immutable=1` (no journal or lock files, works on read-only media).
fn uri(path: &Path) -> String {
    let mut s = String::from("file:");
    for c in path.to_string_lossy().chars() {
        match c {
            '%' => s.push_str("%25"),
            '?' => s.push_str("%3f"),
            '#' => s.push_str("%23"),
            c => s.push(c),
        }
    }
    s.push_str("?immutable=1");
    s
}

/// `message_definitions` (rosbag2 ≥ iron), type name → definition text; empty if absent.
fn read_definitions(db: &Connection) -> HashMap<String, String> {
    let mut out = HashMap::new();
    if let Ok(mut stmt) =
        db.prepare("SELECT topic_type, encoded_message_definition FROM message_definitions")
    {
        if let Ok(rows) =
            stmt.query_map([], |r| Ok((r.get::<_, String>(0)?, r.get::<_, String>(1)?)))
        {
            out.extend(rows.flatten());
        }
    }
    out
}

/// Walks the wanted messages of one [`SqliteFile`] (lending iterator).
pub(crate) struct SqliteIter<'a> {
    file: &'a SqliteFile,
    last_id: i64,
    /// (registry index, log time ns, body) rows fetched but not yet returned.
    batch: VecDeque<(usize, u64, Vec<u8>)>,
    body: Vec<u8>,
    /// Query for the wanted topics, built on first use.
    sql: Option<String>,
    done: bool,
}

impl SqliteIter<'_> {
    pub fn next_raw(&mut self, wanted: &[bool]) -> Option<Result<RawRef<'_>, RosError>> {
        if self.batch.is_empty() && !self.done {
            if let Err(e) = self.fetch(wanted) {
                self.done = true;
                return Some(Err(e));
            }
        }
        let (conn, t, data) = self.batch.pop_front()?;
        self.body = if self.file.message_zstd {
            match unzstd(&data) {
                Ok(v) => v,
                Err(e) => {
                    return Some(Err(RosError::Corrupt {
                        path: self.file.path.clone(),
                        offset: 0,
                        what: "zstd message",
                        detail: format!("at t={t} ns: {e}"),
                    }))
                }
            }
        } else {
            data
        };
        Some(Ok(RawRef {
            conn,
            log_time_ns: t,
            data: &self.body,
        }))
    }

    fn fetch(&mut self, wanted: &[bool]) -> Result<(), RosError> {
        let file = self.file;
        let err = |e| RosError::Sqlite {
            path: file.path.clone(),
            source: e,
        };
        let sql = self.sql.get_or_insert_with(|| {
            let ids: Vec<String> = file
                .topic_map
                .iter()
                .filter(|(_, &conn)| wanted.get(conn).copied().unwrap_or(false))
                .map(|(id, _)| id.to_string())
                .collect();
            format!(
                "SELECT id, topic_id, timestamp, data FROM messages WHERE id > ?1 AND topic_id IN ({}) ORDER BY id LIMIT ?2",
                ids.join(",")
            )
        });
        let mut stmt = file.db.prepare_cached(sql).map_err(err)?;
        let mut rows = stmt.query(params![self.last_id, BATCH]).map_err(err)?;
        let mut n = 0;
        while let Some(row) = rows.next().map_err(err)? {
            let id: i64 = row.get(0).map_err(err)?;
            let topic_id: i64 = row.get(1).map_err(err)?;
            let t: i64 = row.get(2).map_err(err)?;
            let data: Vec<u8> = row.get(3).map_err(err)?;
            self.last_id = id;
            n += 1;
            if let Some(&conn) = file.topic_map.get(&topic_id) {
                self.batch.push_back((conn, t.max(0) as u64, data));
            }
        }
        if n < BATCH {
            self.done = true;
        }
        Ok(())
    }
}
