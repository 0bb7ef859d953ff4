//! The docs' command lines are the binary's: every `hddas …` (or `target/…/hddas …`, `cargo run
//! --release -- …`) command shown in README.md and the Markdown under docs/, in a code block or inline, names
//! only flags that its subcommand's `--help` lists; every complete one (no `…`) parses as the
//! binary parses it (values included); the cheap ones (`--help`, `modes`) run and exit 0. Every
//! inline flag (`` `--spec run.json` ``) is a flag of some subcommand, or of one of the other tools
//! the docs name ([`OTHER_TOOLS_FLAGS`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Parser;
use hddas_server::cli::Cli;

const BIN: &str = env!("CARGO_BIN_EXE_hddas");

const SUBCOMMANDS: [&str; 9] =
    ["serve", "simulate", "modes", "sweep", "compare", "transmissibility", "bench", "campbell", "merge"];

/// Flags of other tools written inline in the docs (Slurm's `sbatch`), not `hddas` flags.
const OTHER_TOOLS_FLAGS: [&str; 2] = ["--array", "--dependency"];

/// One command shown in the docs.
#[derive(Debug)]
struct Shown {
    place: String,
    /// The words after `hddas`.
    words: Vec<String>,
    /// Shown inline with no flag (`` `hddas merge` ``): a command's name in a sentence, not a
    /// command line to parse.
    name_only: bool,
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// README.md and every Markdown file under docs/ (docs/model/ included).
fn doc_files() -> Vec<PathBuf> {
    fn markdown_under(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                markdown_under(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut files = vec![repo().join("README.md")];
    markdown_under(&repo().join("docs"), &mut files);
    files
}

/// Shell words of a line (single and double quotes; no expansion), up to a comment.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut quote: Option<char> = None;
    let mut in_word = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                in_word = true;
            }
            (None, '#') if !in_word => break,
            (None, c) if c.is_whitespace() => {
                if in_word {
                    out.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            (None, c) => {
                word.push(c);
                in_word = true;
            }
        }
    }
    if in_word {
        out.push(word);
    }
    out
}

/// The words after the `hddas` of a command line, if it runs hddas (up to a shell operator).
fn hddas_words(line: &str) -> Option<Vec<String>> {
    let w = words(line);
    let start = w.iter().enumerate().find_map(|(i, t)| {
        // `cargo … -p hddas` names the package, not the binary.
        let package = i > 0 && matches!(w[i - 1].as_str(), "-p" | "--package" | "--bin");
        if !t.contains('=') && !package && (t == "hddas" || t.ends_with("/hddas")) {
            return Some(i + 1);
        }
        (w.len() >= i + 4 && t == "cargo" && w[i + 1] == "run" && w[i + 2] == "--release" && w[i + 3] == "--")
            .then_some(i + 4)
    })?;
    let rest: Vec<String> = w[start..]
        .iter()
        .take_while(|t| !matches!(t.as_str(), "|" | ">" | "&&" | ";" | "&" | "2>&1" | ">>"))
        .map(|t| t.trim_matches(|c| c == '[' || c == ']').to_string())
        .filter(|t| !t.is_empty())
        .collect();
    Some(rest)
}

/// Every command and every inline flag the docs show.
fn shown() -> (Vec<Shown>, Vec<(String, String)>) {
    let mut commands = Vec::new();
    let mut inline_flags = Vec::new();
    for file in doc_files() {
        let name = file.strip_prefix(repo()).unwrap().display().to_string();
        let text = std::fs::read_to_string(&file).unwrap();
        let mut fenced = false;
        let mut pending = String::new();
        for (n, line) in text.lines().enumerate() {
            let place = format!("{name}:{}", n + 1);
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                continue;
            }
            if fenced {
                // A `\` at the end continues the command on the next line.
                if let Some(head) = line.strip_suffix('\\') {
                    pending.push_str(head);
                    pending.push(' ');
                    continue;
                }
                let whole = std::mem::take(&mut pending) + line;
                if let Some(words) = hddas_words(&whole) {
                    commands.push(Shown { place, words, name_only: false });
                }
                continue;
            }
            // Inline code spans.
            for (k, span) in line.split('`').enumerate() {
                if k % 2 == 0 {
                    continue;
                }
                if let Some(words) = hddas_words(span) {
                    let name_only = words.len() <= 1;
                    commands.push(Shown { place: place.clone(), words, name_only });
                } else if span.starts_with("--") && span.len() > 2 {
                    let flag = span.split([' ', '=']).next().unwrap().to_string();
                    inline_flags.push((place.clone(), flag));
                }
            }
        }
    }
    (commands, inline_flags)
}

/// `hddas SUB --help` of every subcommand.
fn helps() -> BTreeMap<&'static str, String> {
    SUBCOMMANDS
        .iter()
        .map(|sub| {
            let out = Command::new(BIN).args([sub, "--help"]).output().unwrap();
            assert!(out.status.success(), "{sub} --help");
            (*sub, String::from_utf8(out.stdout).unwrap())
        })
        .collect()
}

/// Whether `help` lists `flag` (as a whole flag, not the prefix of a longer one).
fn lists(help: &str, flag: &str) -> bool {
    help.match_indices(flag).any(|(i, _)| {
        let before = help[..i].chars().next_back().is_none_or(|c| c.is_whitespace() || c == ',' || c == '[');
        let after = help[i + flag.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '-' || c == '.' || c == '_'));
        before && after
    })
}

/// The subcommand a command's words name (none: `serve`, the default).
fn subcommand(words: &[String]) -> &'static str {
    SUBCOMMANDS.iter().find(|s| words.first().is_some_and(|w| w == *s)).copied().unwrap_or("serve")
}

#[test]
fn every_flag_the_docs_show_is_in_its_subcommand_s_help() {
    let helps = helps();
    let (commands, inline_flags) = shown();
    assert!(commands.len() > 40, "the docs show many commands; found {}", commands.len());
    let mut wrong = Vec::new();
    for c in &commands {
        let sub = subcommand(&c.words);
        for w in c.words.iter().filter(|w| w.starts_with("--")) {
            let flag = w.split('=').next().unwrap();
            if !lists(&helps[sub], flag) {
                wrong.push(format!("{}: `hddas {sub}` has no {flag} (hddas {})", c.place, c.words.join(" ")));
            }
        }
    }
    for (place, flag) in &inline_flags {
        if !helps.values().any(|h| lists(h, flag)) && !OTHER_TOOLS_FLAGS.contains(&flag.as_str()) {
            wrong.push(format!("{place}: no hddas subcommand has {flag}"));
        }
    }
    assert!(wrong.is_empty(), "the docs name flags the binary does not have:\n{}", wrong.join("\n"));
}

#[test]
fn every_complete_command_the_docs_show_parses_and_the_cheap_ones_run() {
    let (commands, _) = shown();
    let mut wrong = Vec::new();
    let mut ran = 0;
    let complete = |c: &&Shown| !c.name_only && !c.words.iter().any(|w| w.contains('…') || w.contains("..."));
    for c in commands.iter().filter(complete) {
        let argv = std::iter::once("hddas".to_string()).chain(c.words.iter().cloned());
        match Cli::try_parse_from(argv) {
            Ok(_) => {}
            // `--help` is an "error" that prints the help.
            Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => {}
            Err(e) => wrong.push(format!("{}: hddas {}\n{e}", c.place, c.words.join(" "))),
        }
        let cheap = subcommand(&c.words) == "modes" || c.words.iter().any(|w| w == "--help" || w == "-h");
        if cheap {
            let out = Command::new(BIN).args(&c.words).output().unwrap();
            ran += 1;
            if !out.status.success() {
                wrong.push(format!(
                    "{}: hddas {} exited {:?}: {}",
                    c.place,
                    c.words.join(" "),
                    out.status.code(),
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
        }
    }
    assert!(ran >= 3, "the docs show `modes` and `--help` commands; ran {ran}");
    assert!(wrong.is_empty(), "docs' commands the binary refuses:\n{}", wrong.join("\n"));
}
