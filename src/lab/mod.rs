//! The laboratory tests (the paper's four, the stacked shear and the wall beyond them),
//! each a folder with a config in and a result out and a type that implements
//! [`LabTest`]; [`registry`] is the one list of them. Beside them, the pieces they share:
//! the compression driver, bags and scenes of several bags, specimens, plans and estimates,
//! the run context with its observers, guard and checkpoints, and jobs on threads.

pub mod bag;
pub mod bag_friction;
pub mod bag_tensile;
pub mod bags;
pub mod checkpoint;
pub mod compression;
pub mod context;
pub mod guard;
pub mod jobs;
pub mod kind;
pub mod observe;
pub mod plan;
pub mod preset;
pub mod registry;
pub mod soil_biaxial;
pub mod soilbag;
pub mod soilbag_wall;
pub mod specimen;
pub mod stacked_shear;
pub mod sweep;
pub mod test;
pub mod theory;

pub use kind::TestKind;
pub use preset::Preset;
pub use registry::{dispatch, Registered};
pub use sweep::SweepPoint;
pub use test::{LabTest, TestVisitor};
