//! Which lab test ([`TestKind`], declared by the list in [`super::registry`]): its name in
//! the experiment files, the campaign's folders and the command lines, and the campaign's
//! tests.

use super::preset::allowed;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lab::Preset;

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
