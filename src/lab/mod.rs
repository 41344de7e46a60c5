//! The paper's laboratory tests, each a module with a config in and a result out.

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
pub mod registry;
pub mod soil_biaxial;
pub mod soilbag;
pub mod soilbag_wall;
pub mod specimen;
pub mod stacked_shear;
pub mod sweep;
pub mod test;
pub mod theory;

pub use kind::{Preset, TestKind};
pub use registry::dispatch;
pub use sweep::SweepPoint;
pub use test::{LabTest, TestVisitor};
