//! Deterministic slices of a study's grid, so the grid can run as N independent jobs (a Slurm
//! array, a Kubernetes indexed Job) and be merged back into the very same result.
//!
//! Shard K of N (K counted from 1) holds the cells i with i mod N = K − 1, in grid order: an
//! interleaved slice, so each shard gets cells from every part of the grid (speeds, and so run
//! costs, are spread evenly rather than the slow high-speed cells all landing in the last shard).
//! Every cell is an independent run, so a cell's result does not depend on which shard ran it.

use serde::{Deserialize, Serialize};

/// Shard `index` of `count` (1 ≤ index ≤ count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole grid as one shard.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N`; the error says what is allowed.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard must be K/N with whole numbers 1 ≤ K ≤ N (e.g. 2/8), got {text:?}");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) =
            (k.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The grid cells (indices into the grid of `total` cells) this shard runs, in order.
    pub fn cells(self, total: usize) -> Vec<usize> {
        (self.index - 1..total).step_by(self.count).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shards_of_a_grid_cover_every_cell_exactly_once() {
        for count in 1..6 {
            let mut all: Vec<usize> = (1..=count).flat_map(|index| Shard { index, count }.cells(17)).collect();
            all.sort_unstable();
            assert_eq!(all, (0..17).collect::<Vec<_>>(), "N = {count}");
        }
    }

    #[test]
    fn parse_accepts_k_of_n_and_refuses_out_of_range() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(Shard::parse(bad).unwrap_err().contains("1 ≤ K ≤ N"), "{bad}");
        }
    }
}
