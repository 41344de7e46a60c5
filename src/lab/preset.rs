//! Which preset of a lab test: the starting values an experiment file changes, by the name
//! files, folders and command lines give them.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The starting values of a lab test, which an experiment file changes.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The paper's specimens and loading.
    Paper,
    /// A small, short version of them, for tests and quick campaigns.
    Quick,
}

impl Preset {
    /// Both, the paper's first.
    pub const ALL: [Preset; 2] = [Preset::Paper, Preset::Quick];

    /// `paper` or `quick`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Quick => "quick",
        }
    }

    /// Parses a [`Preset::name`].
    pub fn parse(s: &str) -> Result<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::invalid("preset", s, allowed(&Preset::ALL.map(Preset::name))))
    }
}

/// `a, b or c`.
pub(super) fn allowed(names: &[&str]) -> String {
    match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}
