//! Bonds between disks (the linear contact bond of the bag).

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, Result};

/// The parameters of a linear contact bond.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondParams {
    /// Normal stiffness (N/m per metre of thickness), acting in tension and compression.
    pub kn: f64,
    /// Shear stiffness (N/m per metre of thickness), no slip while bonded.
    pub ks: f64,
    /// Tensile strength: normal force at which the bond breaks (N per metre of thickness).
    pub tensile_strength: f64,
    /// Shear strength: shear force at which the bond breaks (N per metre of thickness).
    pub shear_strength: f64,
}

impl BondParams {
    /// Checks every field, naming `field` in the error.
    pub fn validate(&self, field: &str) -> Result<()> {
        check_positive(format!("{field}.kn"), self.kn)?;
        check_positive(format!("{field}.ks"), self.ks)?;
        check_positive(format!("{field}.tensile_strength"), self.tensile_strength)?;
        check_positive(format!("{field}.shear_strength"), self.shear_strength)?;
        Ok(())
    }
}

/// A bond to be created between disks `i` and `j` in their initial position.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondSpec {
    /// First disk.
    pub i: usize,
    /// Second disk.
    pub j: usize,
    /// Its parameters.
    pub params: BondParams,
}
