//! `--link URL`: a page's share link, run from the command line as the page runs it.
//!
//! A Run-view link (`/?v=2&damping_ns_per_m=3600&pinned=…`) names run B by its pairs, read over
//! run-spec version `v`'s defaults by the server's own link parser
//! ([`RunSpec::from_link_pairs`], the one `GET /api/run` uses), so a link made against an older
//! version runs what it ran then. The page's own pairs are set aside: `pinned` (run A, which the
//! page runs beside B; the CLI runs B and says so), `lesson` and `step` (which lesson panel is
//! open). A query with no pairs at all (the page's bare address) is today's defaults, as the page
//! reads it.
//!
//! A Studies-view link (`/?view=studies&study=sweep&speeds_rpm=…&v=2&…`,
//! `web/js/studies/study-link.js`) names a study, its parameters and its base spec: the query
//! `GET /api/study` takes, split by the study definition's own reader
//! ([`StudyRequest::from_pairs`]). The study command given the link gets the link's parameters
//! as its flags (see [`study_flags`]), so it runs the cells the page's study runs.

use hddas_core::RunSpec;
use hddas_core::analysis::study::{ParamValue, Study, StudyRequest};

use super::CliError;

/// The keys of the page's own state in a Run-view link, not run-spec fields.
const PINNED: &str = "pinned";
const LESSON_KEYS: [&str; 2] = ["lesson", "step"];
/// The key that names the view (`studies` for a Studies-view link).
const VIEW: &str = "view";

/// A page link, read.
#[derive(Debug, Clone)]
pub struct PageLink {
    /// The study and its parameters, for a Studies-view link.
    pub study: Option<StudyRequest>,
    /// The run spec's pairs (`v` included), decoded, in the link's order.
    spec_pairs: Vec<(String, String)>,
    /// The query had no pairs at all: the page's bare address.
    bare: bool,
    /// The link pins a run A (the page runs it beside B).
    pub pinned: bool,
}

/// The query of `link`: what follows its first `?` (up to a `#`), or the whole text when it has
/// no `?` but looks like a query (`v=2&…`); a bare address has none.
fn query_of(link: &str) -> &str {
    let link = link.trim();
    let link = link.split_once('#').map_or(link, |(before, _)| before);
    match link.split_once('?') {
        Some((_, query)) => query,
        None if link.contains('=') && !link.contains('/') => link,
        None => "",
    }
}

/// Reads a link (the whole address, or its query with or without the `?`).
pub fn parse_link(link: &str) -> Result<PageLink, CliError> {
    // Decoded as the page's URLSearchParams and the server's query extractor decode it: `+` is
    // a space, percent escapes are UTF-8.
    let all: Vec<(String, String)> =
        form_urlencoded::parse(query_of(link).as_bytes()).map(|(k, v)| (k.into_owned(), v.into_owned())).collect();
    let lesson = all.iter().find(|(k, _)| k == LESSON_KEYS[0]).map(|(_, v)| v.clone());
    let pairs: Vec<(String, String)> = all.into_iter().filter(|(k, _)| !LESSON_KEYS.contains(&k.as_str())).collect();
    if let Some(lesson) = lesson
        && pairs.is_empty()
    {
        return Err(CliError::Usage(format!(
            "--link: this link opens the lesson `{lesson}` and no settings; the lesson's settings are the page's \
             own: open the lesson in the page and copy the link it shows then"
        )));
    }
    let bare = pairs.is_empty();
    let studies = pairs.iter().any(|(k, v)| k == VIEW && v == "studies");
    let pinned = pairs.iter().any(|(k, _)| k == PINNED);
    let pairs: Vec<(String, String)> = pairs.into_iter().filter(|(k, _)| k != VIEW && k != PINNED).collect();
    if !studies {
        return Ok(PageLink { study: None, spec_pairs: pairs, bare, pinned });
    }
    let refs: Vec<(&str, &str)> = pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let (request, rest) = StudyRequest::from_pairs(&refs)?;
    let spec_pairs = rest.into_iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    Ok(PageLink { study: Some(request), spec_pairs, bare: false, pinned: false })
}

impl PageLink {
    /// The run spec the link names (a study link: its base spec).
    pub fn spec(&self) -> Result<RunSpec, CliError> {
        if self.bare {
            return Ok(RunSpec::default());
        }
        Ok(RunSpec::from_link_pairs(self.spec_pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())))?)
    }
}

/// What a study command does with a Studies-view link's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFlags {
    /// `(clap argument id, --flag=value)` for each parameter the command has a flag for.
    pub flags: Vec<(String, String)>,
    /// `bench` with `base=bench-preset`: the study runs the bench preset and does not use the
    /// link's spec, so the command runs without `--link` (its own default is that preset).
    pub drop_link: bool,
}

/// The flags that give `command` the parameters of the study `request` names: each parameter's
/// flag is its name with `-` for `_`, except the two the command line words otherwise (`bench`'s
/// `base`; `transmissibility`'s `dampings_ns_per_m`, which is the spec's `--damping-ns-per-m`:
/// the command runs one damping). A link of another study is refused, naming both.
pub fn study_flags(command: &str, request: &StudyRequest) -> Result<StudyFlags, CliError> {
    let study = request.study();
    if study.name() != command {
        return Err(CliError::Usage(format!(
            "--link: this is a link of the `{}` study; run it with `hddas {} --link …`",
            study.name(),
            study.name()
        )));
    }
    let mut out = StudyFlags { flags: Vec::new(), drop_link: false };
    for (info, value) in study.info().params.iter().zip(&request.params.values) {
        let text = value.to_text();
        match (study, info.name, value) {
            (Study::Rig, "base", _) => out.drop_link = text == "bench-preset",
            (Study::Transmissibility, "dampings_ns_per_m", ParamValue::List(list)) => match list[..] {
                [] => {}
                [one] => out.flags.push(("damping_ns_per_m".into(), format!("--damping-ns-per-m={one}"))),
                _ => {
                    return Err(CliError::Usage(format!(
                        "--link: the link's transmissibility runs {} dampings ({text}); `hddas transmissibility` runs \
                         one: give each with --damping-ns-per-m",
                        list.len()
                    )));
                }
            },
            // An empty list is the parameter's "the spec's own" default, the flag's default too.
            (_, _, ParamValue::List(list)) if list.is_empty() => {}
            (_, name, _) => out.flags.push((name.to_string(), format!("--{}={text}", name.replace('_', "-")))),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_link_is_read_over_its_version_and_the_page_s_own_pairs_set_aside() {
        let link = "http://127.0.0.1:8080/?v=2&damping_ns_per_m=3600&seed=7&pinned=seed%3D3&lesson=ump&step=2#x";
        let read = parse_link(link).unwrap();
        assert!(read.pinned && read.study.is_none());
        let want = RunSpec::from_link_pairs([("v", "2"), ("damping_ns_per_m", "3600"), ("seed", "7")]).unwrap();
        assert_eq!(read.spec().unwrap(), want);
        // The query alone, with or without `?`, reads the same.
        assert_eq!(parse_link("?v=2&damping_ns_per_m=3600&seed=7").unwrap().spec().unwrap(), want);
        assert_eq!(parse_link("v=2&damping_ns_per_m=3600&seed=7").unwrap().spec().unwrap(), want);
        // The bare address is today's defaults (the page's reading), a link without `v` version 1.
        assert_eq!(parse_link("http://127.0.0.1:8080/").unwrap().spec().unwrap(), RunSpec::default());
        assert_eq!(parse_link("?seed=7").unwrap().spec().unwrap(), RunSpec::from_link_pairs([("seed", "7")]).unwrap());
        // A bad pair is refused naming its field, as the server refuses it.
        match parse_link("?v=2&speed_rpm=5000").unwrap().spec() {
            Err(CliError::Spec(e)) => assert_eq!(e.field, "speed_rpm"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(parse_link("?lesson=ump&step=2"), Err(CliError::Usage(_))));
    }

    #[test]
    fn a_study_link_gives_its_parameters_as_the_command_s_flags() {
        let read =
            parse_link("/?view=studies&study=sweep&speeds_rpm=100,400&dampings_ns_per_m=1200,3600&seeds=&v=2&seed=3")
                .unwrap();
        let request = read.study.as_ref().unwrap();
        assert_eq!(read.spec().unwrap(), RunSpec::from_link_pairs([("v", "2"), ("seed", "3")]).unwrap());
        let flags = study_flags("sweep", request).unwrap();
        let texts: Vec<&str> = flags.flags.iter().map(|(_, f)| f.as_str()).collect();
        assert_eq!(texts, ["--speeds-rpm=100,400", "--dampings-ns-per-m=1200,3600"]);
        assert!(matches!(study_flags("compare", request), Err(CliError::Usage(m)) if m.contains("hddas sweep")));
        let bench = parse_link("?view=studies&study=bench&base=bench-preset&segment_s=2&v=5").unwrap();
        let flags = study_flags("bench", bench.study.as_ref().unwrap()).unwrap();
        assert!(flags.drop_link);
        assert_eq!(flags.flags, [("segment_s".to_string(), "--segment-s=2".to_string())]);
        let t = parse_link("?view=studies&study=transmissibility&dampings_ns_per_m=2300&v=5").unwrap();
        let flags = study_flags("transmissibility", t.study.as_ref().unwrap()).unwrap();
        assert!(flags.flags.contains(&("damping_ns_per_m".into(), "--damping-ns-per-m=2300".into())));
        let t = parse_link("?view=studies&study=transmissibility&dampings_ns_per_m=2300,3600&v=5").unwrap();
        assert!(study_flags("transmissibility", t.study.as_ref().unwrap()).is_err());
    }
}
