//! The list of studies ([`Study::ALL`]) and each one's definition ([`Study::info`]), and what
//! is derived from the table as a whole: `GET /api/studies` and the table of `docs/studies.md`.

use serde_json::{Value, json};

use super::info::{Study, StudyInfo};
use super::params::{MAX_SEEDS, ParamDefault, ParamInfo};
use super::plan::MAX_CELLS;
use super::{campbell, compare, rig, sweep, transmissibility};
use crate::run_spec::SpecError;

impl Study {
    pub const ALL: [Study; 5] = [Self::Sweep, Self::Compare, Self::Transmissibility, Self::Rig, Self::Campbell];

    /// The study's definition.
    pub fn info(self) -> &'static StudyInfo {
        match self {
            Self::Sweep => &sweep::INFO,
            Self::Compare => &compare::INFO,
            Self::Transmissibility => &transmissibility::INFO,
            Self::Rig => &rig::INFO,
            Self::Campbell => &campbell::INFO,
        }
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The study of that name; the error lists the studies.
    pub fn parse(name: &str) -> Result<Study, SpecError> {
        Self::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|s| s.name()).collect();
            SpecError::invalid(
                "study",
                name,
                format!("one of {}", names.join(", ")),
                format!("there is no study {name:?}; the studies are {}", names.join(", ")),
            )
        })
    }
}

/// `GET /api/studies`: every study with its parameters, and the cell cap.
pub fn studies_json() -> Value {
    let studies: Vec<Value> = Study::ALL
        .iter()
        .map(|s| {
            let i = s.info();
            json!({
                "name": i.name,
                "title": i.title,
                "figure": i.figure,
                "description": i.description,
                "params": i.params.iter().map(ParamInfo::to_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "max_cells": MAX_CELLS, "max_seeds": MAX_SEEDS, "studies": studies })
}

/// The parameter table of every study as Markdown, as `docs/studies.md` prints it (a test keeps
/// the two the same).
pub fn params_markdown() -> String {
    let mut out =
        String::from("| study | parameter | unit | allowed | default | why |\n| --- | --- | --- | --- | --- | --- |\n");
    for s in Study::ALL {
        for p in s.info().params {
            let default = match p.default {
                ParamDefault::List([]) => "the spec's own".to_string(),
                _ => p.default_value().to_json_as(p.integer).to_string().replace(',', ", ").replace('"', ""),
            };
            out.push_str(&format!(
                "| `{}` | `{}` | {} | {} | {} | {} |\n",
                s.name(),
                p.name,
                if p.unit.is_empty() { "—" } else { p.unit },
                p.allowed(),
                default,
                p.default_reason
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::study::StudyRequest;
    use crate::run_spec::RunSpec;
    use crate::run_spec::field_table;

    #[test]
    fn every_parameter_default_is_allowed_and_no_name_is_a_spec_field() {
        for s in Study::ALL {
            let info = s.info();
            assert_eq!(info.study, s);
            assert!(info.params.iter().any(|p| p.name == "seeds"), "{}: every study has seeds", info.name);
            for p in info.params {
                assert!(field_table::field(p.name).is_none(), "{} collides with a run-spec field", p.name);
                assert_ne!(p.name, "study");
                assert!(p.parse(&p.default_value().to_text()).is_ok() || p.own.is_some(), "{}", p.name);
                assert!(!p.default_reason.is_empty(), "{}.{} needs the reason of its default", info.name, p.name);
            }
            let plan = StudyRequest::defaults(s).plan(&RunSpec::default()).unwrap();
            assert!(!plan.cells.is_empty() && plan.cells.len() <= MAX_CELLS, "{}", info.name);
        }
    }

    #[test]
    fn docs_studies_md_prints_the_parameter_table() {
        let docs = include_str!("../../../../docs/studies.md");
        let table = params_markdown();
        assert!(docs.contains(&table), "docs/studies.md must hold this table:\n{table}");
    }
}
