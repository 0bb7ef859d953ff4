//! Shard files: what `--shard K/N` writes and `hddas merge` reads back.
//!
//! A shard file is JSON: `format`, the `study` name, the `shard` (index, count), the study's
//! `params` (the base run spec included), the grid's `total_cells` and the `cells` it ran, each
//! as `{ "cell": i, "result": … }`. Merge refuses shards whose study, params or count differ, a
//! shard given twice, or a missing one, naming the files. Numbers keep their exact f64 values
//! through the file (serde_json with float_roundtrip), so the merged tables are bit-identical to
//! an unsharded run's.

use std::path::{Path, PathBuf};

use clap::Args;
use hddas_core::analysis::shard::Shard;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::CliError;
use super::study_args::StudyRun;

/// The shard-file format written and read by this version. Format 2: `params` is the base spec
/// and the study's parameters as given (`{name: value}`, [`super::study_args::StudyRun::shard_params`]),
/// each cell's result the study's own cell (format 1 held each command's own params and points).
pub const SHARD_FORMAT: &str = "hddas-shard/2";

/// One cell's result in a shard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardCell {
    pub cell: usize,
    pub result: Value,
}

/// A shard file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    pub format: String,
    pub study: String,
    pub shard: Shard,
    pub params: Value,
    pub total_cells: usize,
    pub cells: Vec<ShardCell>,
}

/// `--shard K/N` and `--shard-out FILE`, the same on every grid study.
#[derive(Debug, Clone, Default, Args)]
pub struct ShardArgs {
    /// Run only shard K of N of the study's cells (K from 1) and write a shard file for `hddas
    /// merge` (the tables and figure come from the merge, so `--csv`, `--json-out`, `--svg` and
    /// `--json` are refused). The cells: sweep speeds × dampings × seeds; campbell speeds ×
    /// seeds; compare models × seeds; transmissibility and bench their seeds (two or more).
    #[arg(long, value_name = "K/N", value_parser = Shard::parse, conflicts_with_all = ["csv", "json_out", "svg", "json"])]
    pub shard: Option<Shard>,
    /// Where `--shard` writes its shard file (default: STUDY-shard-K-of-N.json).
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub shard_out: Option<PathBuf>,
}

impl ShardArgs {
    /// The grid cells (row-major indices) this invocation runs: all of them without `--shard`.
    pub fn cells(&self, total: usize) -> Vec<usize> {
        self.shard.unwrap_or(Shard::ALL).cells(total)
    }

    /// Runs this invocation's cells of `run`'s plan (all of them without `--shard`): with
    /// `--shard`, writes them as the shard's file (its `params` the run's, with the command's own
    /// output options `extra`) and gives `None`; without it, gives every cell's result in grid
    /// order for the study's tables and figure.
    pub fn run_plan(&self, run: &StudyRun, extra: Map<String, Value>) -> Result<Option<Vec<Value>>, CliError> {
        let plan = &run.plan;
        let total = plan.cells.len();
        let cells = self.cells(total);
        let results = plan.run_cells(&cells);
        if self.write_if_sharded(plan.study.name(), &run.shard_params(extra), total, &cells, results.iter().cloned())? {
            return Ok(None);
        }
        Ok(Some(results))
    }

    /// With `--shard`, writes the results of `cells` (as [`ShardArgs::cells`] gave them) as the
    /// shard's file of `study` and says so on stderr, returning true; without it, false.
    pub fn write_if_sharded(
        &self,
        study: &str,
        params: &impl Serialize,
        total: usize,
        cells: &[usize],
        results: impl IntoIterator<Item = Value>,
    ) -> Result<bool, CliError> {
        let Some(shard) = self.shard else { return Ok(false) };
        let file = ShardFile {
            format: SHARD_FORMAT.into(),
            study: study.into(),
            shard,
            params: serde_json::to_value(params).unwrap_or_default(),
            total_cells: total,
            cells: cells.iter().zip(results).map(|(&cell, result)| ShardCell { cell, result }).collect(),
        };
        let path = write_shard(self.shard_out.as_deref(), &file)?;
        eprintln!(
            "shard {}/{}: {} of {total} cells written to {}",
            shard.index,
            shard.count,
            cells.len(),
            path.display()
        );
        Ok(true)
    }
}

/// Writes a shard file to `path` (`--shard-out`, or `STUDY-shard-K-of-N.json` by default).
pub fn write_shard(path: Option<&Path>, file: &ShardFile) -> Result<PathBuf, CliError> {
    let path = path.map(Path::to_path_buf).unwrap_or_else(|| {
        PathBuf::from(format!("{}-shard-{}-of-{}.json", file.study, file.shard.index, file.shard.count))
    });
    let text = serde_json::to_string_pretty(file).unwrap_or_default() + "\n";
    super::study_output::write_file("--shard-out", &path, &text)?;
    Ok(path)
}

/// Reads shard files and checks they are the N shards of one study: the study, its params and
/// the results of every cell in grid order.
pub fn merge_shards(paths: &[PathBuf]) -> Result<(String, Value, Vec<Value>), CliError> {
    let mut files = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path).map_err(|e| CliError::Io(format!("shard {}: {e}", path.display())))?;
        let file: ShardFile = serde_json::from_str(&text).map_err(|e| {
            CliError::Usage(format!("shard {} is not a shard file ({SHARD_FORMAT}): {e}", path.display()))
        })?;
        if file.format != SHARD_FORMAT {
            return Err(CliError::Usage(format!(
                "shard {} has format {:?}; this hddas reads {SHARD_FORMAT:?}",
                path.display(),
                file.format
            )));
        }
        files.push((path, file));
    }
    let Some((first_path, first)) = files.first() else {
        return Err(CliError::Usage("merge needs at least one shard file".into()));
    };
    let count = first.shard.count;
    let mut seen: Vec<Option<&PathBuf>> = vec![None; count];
    for (path, f) in &files {
        let differs = if f.study != first.study {
            Some("study")
        } else if f.params != first.params {
            Some("parameters (run spec, grid or seeds)")
        } else if f.shard.count != count || f.total_cells != first.total_cells {
            Some("shard count")
        } else {
            None
        };
        if let Some(what) = differs {
            return Err(CliError::Usage(format!(
                "shards {} and {} are of different studies: their {what} differ; merge only the shards of one run",
                first_path.display(),
                path.display()
            )));
        }
        let slot = &mut seen[f.shard.index - 1];
        if let Some(other) = slot {
            return Err(CliError::Usage(format!(
                "shard {}/{count} given twice: {} and {}",
                f.shard.index,
                other.display(),
                path.display()
            )));
        }
        *slot = Some(path);
    }
    let missing: Vec<String> =
        seen.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(k, _)| format!("{}/{count}", k + 1)).collect();
    if !missing.is_empty() {
        let given: Vec<String> =
            files.iter().map(|(path, f)| format!("{} ({}/{count})", path.display(), f.shard.index)).collect();
        return Err(CliError::Usage(format!(
            "missing shard(s) {} of the {count}; given: {}",
            missing.join(", "),
            given.join(", ")
        )));
    }
    let mut results: Vec<Option<Value>> = vec![None; first.total_cells];
    for (path, f) in &files {
        let expected = f.shard.cells(f.total_cells);
        let got: Vec<usize> = f.cells.iter().map(|c| c.cell).collect();
        if got != expected {
            return Err(CliError::Usage(format!(
                "shard {} does not hold the cells of shard {}/{count}",
                path.display(),
                f.shard.index
            )));
        }
        for c in &f.cells {
            results[c.cell] = Some(c.result.clone());
        }
    }
    let results = results.into_iter().map(|r| r.expect("every cell is in exactly one shard")).collect();
    Ok((first.study.clone(), first.params.clone(), results))
}
