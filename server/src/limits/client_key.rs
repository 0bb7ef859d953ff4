//! Who a client is: its address with the host part masked off (IPv4 /32 and IPv6 /64 by
//! default, `--client-prefix-v4` / `--client-prefix-v6`). Every per-client share of the server
//! (connections, websockets, runs, run slots, memory) is keyed by this.
//!
//! Why a prefix: an IPv6 host is normally given a whole /64 (RFC 4291 §2.5.1, RFC 7421), so
//! counting per exact address would let one machine be 2⁶⁴ clients. An IPv4-mapped IPv6
//! address (`::ffff:a.b.c.d`, what a dual-stack listener reports for IPv4 peers) is treated as
//! the IPv4 address it carries.

use std::fmt;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr};

/// A client: an address prefix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClientKey {
    /// The address with the bits past the prefix set to zero.
    network: IpAddr,
    /// The prefix length in bits.
    prefix: u8,
}

/// The prefix lengths that make addresses one client.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClientPrefixes {
    /// Bits of an IPv4 address that name a client (1–32; default 32: each address).
    pub v4: u8,
    /// Bits of an IPv6 address that name a client (1–128; default 64: each /64 network).
    pub v6: u8,
}

impl Default for ClientPrefixes {
    fn default() -> Self {
        Self { v4: 32, v6: 64 }
    }
}

impl ClientPrefixes {
    /// The client `ip` belongs to.
    pub fn client_of(&self, ip: IpAddr) -> ClientKey {
        match ip {
            IpAddr::V4(v4) => ClientKey::v4(v4, self.v4),
            IpAddr::V6(v6) => match v6.to_ipv4_mapped() {
                Some(v4) => ClientKey::v4(v4, self.v4),
                None => ClientKey::v6(v6, self.v6),
            },
        }
    }

    /// Prefix lengths out of range, as a usage error naming the flag.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=32).contains(&self.v4) {
            return Err(format!("--client-prefix-v4 must be 1 to 32 bits, got {}", self.v4));
        }
        if !(1..=128).contains(&self.v6) {
            return Err(format!("--client-prefix-v6 must be 1 to 128 bits, got {}", self.v6));
        }
        Ok(())
    }
}

impl ClientKey {
    fn v4(ip: Ipv4Addr, prefix: u8) -> Self {
        let prefix = prefix.min(32);
        let mask = if prefix == 0 { 0 } else { u32::MAX << (32 - u32::from(prefix)) };
        Self { network: IpAddr::V4(Ipv4Addr::from(u32::from(ip) & mask)), prefix }
    }

    fn v6(ip: Ipv6Addr, prefix: u8) -> Self {
        let prefix = prefix.min(128);
        let mask = if prefix == 0 { 0 } else { u128::MAX << (128 - u32::from(prefix)) };
        Self { network: IpAddr::V6(Ipv6Addr::from(u128::from(ip) & mask)), prefix }
    }

    /// The client of exactly `ip` (a /32 or /128), for tests and tools.
    pub fn exact(ip: IpAddr) -> Self {
        match ip {
            IpAddr::V4(v4) => Self::v4(v4, 32),
            IpAddr::V6(v6) => Self::v6(v6, 128),
        }
    }
}

impl fmt::Display for ClientKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.network, self.prefix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(p: ClientPrefixes, ip: &str) -> ClientKey {
        p.client_of(ip.parse().unwrap())
    }

    #[test]
    fn an_ipv6_slash_64_is_one_client_and_ipv4_addresses_are_each_their_own() {
        let p = ClientPrefixes::default();
        assert_eq!(key(p, "2001:db8:1:2::1"), key(p, "2001:db8:1:2:ffff:ffff:ffff:ffff"));
        assert_ne!(key(p, "2001:db8:1:2::1"), key(p, "2001:db8:1:3::1"));
        assert_ne!(key(p, "127.0.0.1"), key(p, "127.0.0.2"));
        assert_eq!(key(p, "::ffff:10.0.0.7"), key(p, "10.0.0.7"), "IPv4-mapped is the IPv4 address");
        assert_eq!(key(p, "2001:db8:1:2::1").to_string(), "2001:db8:1:2::/64");
    }

    #[test]
    fn shorter_prefixes_join_addresses() {
        let p = ClientPrefixes { v4: 24, v6: 48 };
        assert_eq!(key(p, "127.0.0.1"), key(p, "127.0.0.200"));
        assert_ne!(key(p, "127.0.0.1"), key(p, "127.0.1.1"));
        assert_eq!(key(p, "2001:db8:1:2::1"), key(p, "2001:db8:1:ffff::1"));
        assert!(ClientPrefixes { v4: 0, v6: 64 }.check().unwrap_err().contains("--client-prefix-v4"));
        assert!(ClientPrefixes { v4: 32, v6: 129 }.check().unwrap_err().contains("--client-prefix-v6"));
    }
}
