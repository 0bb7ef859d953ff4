//! What a study is: its name in the list of studies ([`Study`]) and its definition
//! ([`StudyInfo`]: name, title, figure, parameter table). The list itself, and each study's
//! definition, are in `catalog.rs`.

use serde::Serialize;

use super::params::ParamInfo;

/// The studies, in the order they are listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Study {
    Sweep,
    Compare,
    Transmissibility,
    /// The test rig's study (the paper's bench validation); its persisted name is `bench`.
    #[serde(rename = "bench")]
    Rig,
    Campbell,
}

/// One study's definition.
#[derive(Debug)]
pub struct StudyInfo {
    pub study: Study,
    /// Its name in queries and on the command line (`sweep`).
    pub name: &'static str,
    pub title: &'static str,
    /// The paper's figure it reproduces ("Figs. 11–12"; "—" for none).
    pub figure: &'static str,
    /// One line for a person.
    pub description: &'static str,
    /// Its parameters, in the order they are shown and written.
    pub params: &'static [ParamInfo],
}
