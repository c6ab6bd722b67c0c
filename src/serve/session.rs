//! The session store: loaded aircraft by session id (`s1`, `s2`, ...).

use super::error::ServeError;
use crate::vehicle::Vehicle;
use std::collections::HashMap;

/// One loaded aircraft.
#[derive(Debug, Clone)]
pub struct Session {
    /// Where it came from (a path, or `aircraft_doc`).
    pub source: String,
    pub vehicle: Vehicle<f64>,
}

/// Sessions by id; ids are never reused within one server.
#[derive(Debug, Default)]
pub struct Sessions {
    next: u64,
    map: HashMap<String, Session>,
}

impl Sessions {
    /// Store a session; returns its new id.
    pub fn insert(&mut self, s: Session) -> String {
        self.next += 1;
        let id = format!("s{}", self.next);
        self.map.insert(id.clone(), s);
        id
    }

    /// A session, or an `unknown_session` error naming the open ones.
    pub fn get(&self, id: &str) -> Result<&Session, ServeError> {
        self.map.get(id).ok_or_else(|| self.unknown(id))
    }

    /// Remove a session.
    pub fn remove(&mut self, id: &str) -> Result<Session, ServeError> {
        let e = self.unknown(id);
        self.map.remove(id).ok_or(e)
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    fn unknown(&self, id: &str) -> ServeError {
        let mut open: Vec<&String> = self.map.keys().collect();
        open.sort();
        let open = if open.is_empty() {
            "none is open: load an aircraft first".to_string()
        } else {
            format!(
                "open: {}",
                open.iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        ServeError::new(
            "unknown_session",
            format!("unknown session `{id}` ({open})"),
            Some("session".into()),
        )
    }
}
