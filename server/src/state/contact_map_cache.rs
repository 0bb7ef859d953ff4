//! The server's cache of contact maps (`GET /api/contact-map`), by the spec they hold fixed.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use serde_json::Value;
use tokio::sync::OnceCell;

/// Maps kept (least recently asked for first out).
pub const CACHED_MAPS: usize = 32;

/// One map's place in the cache: filled once, by the first request that computes it.
pub type MapSlot = Arc<OnceCell<Arc<Value>>>;

/// The cache of computed maps, by the JSON of
/// [`contact_map_base`](hddas_core::analysis::contact_map::contact_map_base).
#[derive(Default)]
pub struct ContactMapCache {
    entries: Mutex<VecDeque<(String, MapSlot)>>,
}

impl ContactMapCache {
    /// The cell of `key`, made empty when new; moves it to the back (most recent).
    pub fn slot(&self, key: &str) -> MapSlot {
        // A poisoned lock only means a panic elsewhere while holding it; the list is still valid.
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        let cell = match entries.iter().position(|(k, _)| k == key) {
            Some(i) => entries.remove(i).map(|(_, c)| c).unwrap_or_default(),
            None => Arc::new(OnceCell::new()),
        };
        entries.push_back((key.to_string(), cell.clone()));
        while entries.len() > CACHED_MAPS {
            entries.pop_front();
        }
        cell
    }
}
