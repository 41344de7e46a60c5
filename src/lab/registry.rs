//! The one list of the lab tests. Adding a test is one line here: its kind (the name files,
//! folders and command lines know it by) and its type, which implements
//! [`LabTest`](super::LabTest) in its own folder; everything else about it (presets,
//! configuration keys, plan, run, summary, advice, expected time, export scenes) is a
//! method of that type, reached from a [`TestKind`] through [`dispatch`].

use serde::{Deserialize, Serialize};

use super::test::TestVisitor;

/// Which test a test's type is: given to each type of the list, so that the type needs
/// not name its kind (and the list stays the one place that pairs them).
pub trait Registered {
    /// Its kind.
    const KIND: TestKind;
}

/// Declares the tests: the [`TestKind`] enum with its [`TestKind::ALL`], [`dispatch`], and
/// each type's [`Registered::KIND`].
macro_rules! tests {
    ($($(#[$doc:meta])* $kind:ident => $ty:ty,)*) => {
        /// One of the lab tests; its name ([`TestKind::name`]) is also its section in an
        /// experiment file and its folder in a campaign.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum TestKind {
            $($(#[$doc])* $kind,)*
        }

        impl TestKind {
            /// Every test, in the order of the list.
            pub const ALL: &'static [TestKind] = &[$(TestKind::$kind,)*];
        }

        $(impl Registered for $ty {
            const KIND: TestKind = TestKind::$kind;
        })*

        /// Calls `v` with the type of test `kind`.
        pub fn dispatch<V: TestVisitor>(kind: TestKind, v: V) -> V::Output {
            match kind {
                $(TestKind::$kind => v.visit::<$ty>(),)*
            }
        }
    };
}

tests! {
    /// Soil biaxial test (§2.1, Figs. 1-3; `[soil_biaxial]`).
    SoilBiaxial => super::soil_biaxial::SoilBiaxial,
    /// Bag tensile test (§2.2, Fig. 4; `[bag_tensile]`).
    BagTensile => super::bag_tensile::BagTensile,
    /// Interface friction of bags (§3, Figs. 5-6; `[bag_friction]`).
    BagFriction => super::bag_friction::BagFriction,
    /// Soilbag biaxial compression (§4, Figs. 8-10; `[soilbag]`).
    Soilbag => super::soilbag::Soilbag,
    /// Two stacked soilbags in shear, beyond the paper (`[stacked_shear]`).
    StackedShear => super::stacked_shear::StackedShear,
    /// A wall of soilbags under vertical load, beyond the paper (`[soilbag_wall]`).
    SoilbagWall => super::soilbag_wall::SoilbagWall,
}
