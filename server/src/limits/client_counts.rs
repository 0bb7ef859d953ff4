//! One client's share of a cap on open things (connections, websockets): at most `limit` held
//! at once per [`ClientKey`], each counted until its [`ClientCount`] is dropped.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

use crate::limits::client_key::ClientKey;

/// The counts per client of one cap; shared by everything that takes or gives back a place.
#[derive(Debug)]
pub struct ClientCounts {
    limit: usize,
    counts: Mutex<HashMap<ClientKey, usize>>,
}

/// One place of a client, given back when dropped.
#[derive(Debug)]
pub struct ClientCount {
    counts: Arc<ClientCounts>,
    client: ClientKey,
}

impl ClientCounts {
    /// At most `limit` (at least 1) per client.
    pub fn new(limit: usize) -> Arc<Self> {
        Arc::new(Self { limit: limit.max(1), counts: Mutex::default() })
    }

    pub fn limit(&self) -> usize {
        self.limit
    }

    /// Places `client` holds now.
    pub fn held_by(&self, client: ClientKey) -> usize {
        self.counts().get(&client).copied().unwrap_or(0)
    }

    fn counts(&self) -> MutexGuard<'_, HashMap<ClientKey, usize>> {
        // Only ever left consistent.
        self.counts.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// One more place for `client`, unless it holds its share already.
    pub fn try_take(self: &Arc<Self>, client: ClientKey) -> Option<ClientCount> {
        let mut counts = self.counts();
        let n = counts.entry(client).or_insert(0);
        if *n >= self.limit {
            return None;
        }
        *n += 1;
        Some(ClientCount { counts: self.clone(), client })
    }
}

impl Drop for ClientCount {
    fn drop(&mut self) {
        let mut counts = self.counts.counts();
        if let Some(n) = counts.get_mut(&self.client) {
            *n -= 1;
            if *n == 0 {
                counts.remove(&self.client);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::client_key::ClientPrefixes;

    #[test]
    fn a_client_holds_at_most_its_share_and_a_slash_64_is_one_client() {
        // IPv6 clients cannot be played by the integration tests (only `::1` is bound on a test
        // host), so the /64 grouping of the caps is tested here, on the keys the accept loop makes.
        let prefixes = ClientPrefixes::default();
        let key = |s: &str| prefixes.client_of(s.parse().unwrap());
        let counts = ClientCounts::new(2);
        let a = counts.try_take(key("2001:db8::1")).unwrap();
        let _b = counts.try_take(key("2001:db8::ffff:2")).unwrap();
        assert!(counts.try_take(key("2001:db8::3")).is_none(), "the /64 holds its share");
        assert!(counts.try_take(key("2001:db8:0:1::1")).is_some(), "another /64 is another client");
        drop(a);
        assert_eq!(counts.held_by(key("2001:db8::77")), 1);
        assert!(counts.try_take(key("2001:db8::3")).is_some(), "a place given back is free again");
    }
}
