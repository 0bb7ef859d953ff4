//! Imports run one way. The folders (and top-level files) of `core/src` are layers, bottom up, in
//! the order of [`LAYERS`]; a layer may import from the layers below it and from itself, never from
//! one above, so no two layers import each other. This test reads every `crate::…` path (and
//! every `super::…` path that climbs out of its layer) in `core/src`, fails on one that runs
//! against the order or goes through the crate root (`crate::RunSpec`: name the layer), and
//! prints the folder import graph (`cargo test -p hddas-core --test layers -- --nocapture`), which
//! `docs/layers.md` must show. Since every import goes down the order, no two layers import
//! each other, directly or round a circle.
//!
//! Test modules (after a `#[cfg(test)]` line) may reach up, to check a layer against the one that
//! uses it; they are not part of the library's build graph, and are listed apart.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers of `core/src`, bottom up.
const LAYERS: &[(&str, &str)] = &[
    ("numeric", "small numeric helpers for the inner loop"),
    ("params", "the physical parameter sets and the road's choices"),
    ("model", "one physical concept per file"),
    ("run_spec", "the run spec, its versions, the signals a run records, its cost"),
    ("presets", "the paper's named cases"),
    ("solver", "the coupled time integration"),
    ("analysis", "indices, spectra, the linear model, studies"),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A file's module path inside the crate: `analysis/study/mod.rs` is `[analysis, study]`,
/// `run_spec/versions.rs` is `[run_spec, versions]`, `lib.rs` is `[]`.
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let file = parts.pop().unwrap();
    let stem = file.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The identifiers a path continues with after `prefix::` at `rest`: one (`crate::model::…`), or
/// every first name of a group (`crate::{model::road, params}`).
fn first_names(rest: &str) -> Vec<String> {
    if let Some(group) = rest.strip_prefix('{') {
        let mut names = Vec::new();
        let (mut depth, mut start) = (0, true);
        let mut name = String::new();
        for c in group.chars() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => break,
                '}' => depth -= 1,
                ',' if depth == 0 => start = true,
                c if start && is_ident(c) => name.push(c),
                _ if start && !name.is_empty() => {
                    names.push(std::mem::take(&mut name));
                    start = false;
                }
                _ => {}
            }
        }
        if !name.is_empty() {
            names.push(name);
        }
        names
    } else {
        vec![rest.chars().take_while(|&c| is_ident(c)).collect()]
    }
}

/// One import of a layer by another: (from, to, file:line, test-only).
type Edge = (String, String, String, bool);

fn imports(src: &Path) -> Vec<Edge> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let rel = file.strip_prefix(src).unwrap().to_path_buf();
        let module = module_path(&rel);
        let Some(layer) = module.first().cloned() else { continue }; // lib.rs: the root re-exports
        let text = std::fs::read_to_string(&file).unwrap();
        let (mut in_test, mut inline_mods) = (false, 0usize);
        for (n, line) in text.lines().enumerate() {
            let trimmed = line.trim_start();
            if trimmed.starts_with("#[cfg(test)]") {
                in_test = true;
            }
            let code = trimmed.split("//").next().unwrap_or("");
            let declares_mod =
                code.starts_with("mod ") || code.starts_with("pub mod ") || code.starts_with("pub(crate) mod ");
            if declares_mod && code.trim_end().ends_with('{') {
                inline_mods += 1;
            }
            let at = format!("{}:{}", rel.display(), n + 1);
            // `crate::x`: the layer `x`.
            for (i, _) in code.match_indices("crate::") {
                if i > 0 && code[..i].ends_with(|c: char| is_ident(c)) {
                    continue; // `hddas_core::…` or another crate's `…crate::`
                }
                for name in first_names(&code[i + "crate::".len()..]) {
                    out.push((layer.clone(), name, at.clone(), in_test));
                }
            }
            // `super::super::x` that climbs to the root: the layer `x`.
            for (i, _) in code.match_indices("super::") {
                if i > 0 && (code[..i].ends_with(|c: char| is_ident(c)) || code[..i].ends_with("::")) {
                    continue;
                }
                let mut rest = &code[i..];
                let mut ups = 0;
                while let Some(r) = rest.strip_prefix("super::") {
                    ups += 1;
                    rest = r;
                }
                let depth = module.len() + inline_mods;
                if ups >= depth {
                    for name in first_names(rest) {
                        out.push((layer.clone(), name, at.clone(), in_test));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn imports_run_one_way_from_the_bottom_layer_up() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let order: BTreeMap<&str, usize> = LAYERS.iter().enumerate().map(|(i, (name, _))| (*name, i)).collect();
    let mut graph: BTreeMap<(String, String), usize> = BTreeMap::new();
    let mut tests_up: BTreeSet<(String, String, String)> = BTreeSet::new();
    let mut wrong = Vec::new();
    for (from, to, at, in_test) in imports(&src) {
        let (Some(&f), Some(&t)) = (order.get(from.as_str()), order.get(to.as_str())) else {
            wrong.push(format!("{at}: `{from}` imports `crate::{to}`, which is no layer (name the layer)"));
            continue;
        };
        if from == to {
            continue;
        }
        if t > f {
            if in_test {
                tests_up.insert((from, to, at));
            } else {
                wrong.push(format!("{at}: `{from}` imports `{to}`, a layer above it"));
            }
            continue;
        }
        *graph.entry((from, to)).or_default() += 1;
    }
    println!("{}", render(&graph, &tests_up, true));
    for (name, _) in LAYERS {
        assert!(src.join(name).is_dir() || src.join(format!("{name}.rs")).is_file(), "layer {name} is in core/src");
    }
    let mut folders: Vec<String> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() || p.file_name().is_some_and(|n| n != "lib.rs"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    folders.sort();
    for folder in folders {
        assert!(order.contains_key(folder.as_str()), "core/src/{folder} is in no layer: add it to LAYERS");
    }
    assert!(wrong.is_empty(), "imports against the layers:\n{}", wrong.join("\n"));
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/layers.md")).unwrap();
    let shown = render(&graph, &tests_up, false);
    assert!(doc.contains(&shown), "docs/layers.md shows another graph; put this one in it:\n{shown}");
}

/// The graph as text: each layer, top down, with the layers it imports (the number of paths in
/// the test's output, `counted`; not in the docs, which would change with every import).
fn render(
    graph: &BTreeMap<(String, String), usize>,
    tests_up: &BTreeSet<(String, String, String)>,
    counted: bool,
) -> String {
    let mut out = String::from("```text\n");
    for (name, about) in LAYERS.iter().rev() {
        let below: Vec<String> = LAYERS
            .iter()
            .rev()
            .filter_map(|(to, _)| {
                let n = graph.get(&(name.to_string(), to.to_string()))?;
                Some(if counted { format!("{to} ({n})") } else { to.to_string() })
            })
            .collect();
        let below = if below.is_empty() { "nothing".to_string() } else { below.join(", ") };
        out += &format!("{name:<9} -> {below}\n{:<9}    {about}\n", "");
    }
    out += "```\n";
    if !tests_up.is_empty() {
        out += "\nTest modules that reach up (not part of the library's graph):\n\n";
        let mut seen = BTreeSet::new();
        for (from, to, at) in tests_up {
            let at = if counted { at.as_str() } else { at.split(':').next().unwrap_or(at) };
            if seen.insert((at.to_string(), from, to)) {
                out += &format!("- `{at}`: {from} -> {to}\n");
            }
        }
    }
    out
}
