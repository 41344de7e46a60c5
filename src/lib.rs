//! soilbag: two-dimensional discrete element studies of geotextile soilbags.
//!
//! Soil is modelled as unbonded disks with the linear contact model, the bag as a chain of
//! overlapping bonded disks with the linear contact bond model. A [`model::Model`]
//! describes a simulation once; an [`engine::Engine`] (the hand-written reference solver or
//! the Rapier-based one) runs it.

// `!(x > 0.0)` rejects NaN as well, which is the point of every such check here; and index
// loops over the structure-of-arrays state read more clearly than zipped iterators.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod cli;
pub mod contact;
pub mod dynamics;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod export;
pub mod fit;
pub mod lab;
pub mod math;
pub mod model;
pub mod neighbour;
pub mod output;
pub mod packing;
pub mod paper;
pub mod plot;
pub mod render;
pub mod rng;
pub mod scenes;
pub mod validation;

pub use dynamics::World;
pub use engine::{Engine, EngineKind, RapierEngine, ReferenceEngine};
pub use error::{Error, Result};
pub use math::{vec2, Vec2};
pub use model::Model;
