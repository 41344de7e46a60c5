//! Which lab test ([`TestKind`], declared by the list in [`super::registry`]), and which of
//! its presets: the names the experiment files, the campaign's folders and the command lines
//! share.

use serde::{Deserialize, Serialize};

use super::registry::dispatch;
pub use super::registry::TestKind;
use super::test::{LabTest, TestVisitor};
use crate::error::{Error, Result};

impl TestKind {
    /// The name in files, folders and command lines: the test's [`LabTest::NAME`].
    pub fn name(self) -> &'static str {
        struct Name;
        impl TestVisitor for Name {
            type Output = &'static str;
            fn visit<T: LabTest>(self) -> &'static str {
                T::NAME
            }
        }
        dispatch(self, Name)
    }

    /// Parses a [`TestKind::name`].
    pub fn parse(s: &str) -> Result<TestKind> {
        let names: Vec<&str> = TestKind::ALL.iter().map(|t| t.name()).collect();
        TestKind::ALL.iter().copied().find(|t| t.name() == s).ok_or_else(|| Error::invalid("test", s, allowed(&names)))
    }

    /// The tests the validation campaign runs ([`LabTest::IN_CAMPAIGN`]): the paper's four.
    pub fn campaign() -> Vec<TestKind> {
        struct InCampaign;
        impl TestVisitor for InCampaign {
            type Output = bool;
            fn visit<T: LabTest>(self) -> bool {
                T::IN_CAMPAIGN
            }
        }
        TestKind::ALL.iter().copied().filter(|&t| dispatch(t, InCampaign)).collect()
    }
}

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
fn allowed(names: &[&str]) -> String {
    match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for &t in TestKind::ALL {
            assert_eq!(TestKind::parse(t.name()).unwrap(), t);
            // The name serde gives it in an experiment file is the test's own.
            assert_eq!(serde_json::to_value(t).unwrap(), t.name());
        }
        assert_eq!(
            TestKind::campaign(),
            [TestKind::SoilBiaxial, TestKind::BagTensile, TestKind::BagFriction, TestKind::Soilbag]
        );
        for p in Preset::ALL {
            assert_eq!(Preset::parse(p.name()).unwrap(), p);
        }
    }

    #[test]
    fn an_unknown_name_names_the_field_and_the_allowed_values() {
        assert_eq!(
            TestKind::parse("triaxial").unwrap_err(),
            Error::invalid(
                "test",
                "triaxial",
                "soil_biaxial, bag_tensile, bag_friction, soilbag, stacked_shear or soilbag_wall"
            )
        );
        assert_eq!(Preset::parse("long").unwrap_err(), Error::invalid("preset", "long", "paper or quick"));
    }
}
