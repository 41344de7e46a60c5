//! Which lab test, and which of its presets: the names the experiment files, the campaign's
//! folders and the command lines share.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One of the paper's four lab tests; its name is also its section in an experiment file
/// and its folder in a campaign.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Soil biaxial test (§2.1, Figs. 1-3; `[soil_biaxial]`).
    SoilBiaxial,
    /// Bag tensile test (§2.2, Fig. 4; `[bag_tensile]`).
    BagTensile,
    /// Interface friction of bags (§3, Figs. 5-6; `[bag_friction]`).
    BagFriction,
    /// Soilbag biaxial compression (§4, Figs. 8-10; `[soilbag]`).
    Soilbag,
    /// Two stacked soilbags in shear, beyond the paper (`[stacked_shear]`).
    StackedShear,
    /// A wall of soilbags under vertical load, beyond the paper (`[soilbag_wall]`).
    SoilbagWall,
}

impl TestKind {
    /// Every test: the paper's four in its order, then the stacked shear and the wall.
    pub const ALL: [TestKind; 6] = [
        TestKind::SoilBiaxial,
        TestKind::BagTensile,
        TestKind::BagFriction,
        TestKind::Soilbag,
        TestKind::StackedShear,
        TestKind::SoilbagWall,
    ];

    /// The paper's four, in its order: what the validation campaign runs.
    pub const PAPER: [TestKind; 4] =
        [TestKind::SoilBiaxial, TestKind::BagTensile, TestKind::BagFriction, TestKind::Soilbag];

    /// The name in files, folders and command lines.
    pub fn name(self) -> &'static str {
        match self {
            TestKind::SoilBiaxial => "soil_biaxial",
            TestKind::BagTensile => "bag_tensile",
            TestKind::BagFriction => "bag_friction",
            TestKind::Soilbag => "soilbag",
            TestKind::StackedShear => "stacked_shear",
            TestKind::SoilbagWall => "soilbag_wall",
        }
    }

    /// Parses a [`TestKind::name`].
    pub fn parse(s: &str) -> Result<TestKind> {
        TestKind::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| Error::invalid("test", s, allowed(&TestKind::ALL.map(TestKind::name))))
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
        for t in TestKind::ALL {
            assert_eq!(TestKind::parse(t.name()).unwrap(), t);
        }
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
