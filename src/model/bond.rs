//! Bonds between disks (the linear contact bond of the bag).

use serde::{Deserialize, Serialize};

use crate::error::{check_non_negative, check_positive, Result};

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
    /// Critical damping ratio of a normal dashpot beside the bond's spring (0 = off): it acts
    /// while the bond holds, not on its strength.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub normal_damping: f64,
    /// Critical damping ratio of a shear dashpot beside the bond's shear spring (0 = off).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub shear_damping: f64,
}

/// Whether a dashpot ratio is off: files without bond dashpots do not mention them.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl BondParams {
    /// A bond of stiffnesses `kn`, `ks` and strengths `tensile`, `shear`, without dashpots.
    pub const fn new(kn: f64, ks: f64, tensile: f64, shear: f64) -> Self {
        BondParams { kn, ks, tensile_strength: tensile, shear_strength: shear, normal_damping: 0.0, shear_damping: 0.0 }
    }

    /// True when it has a dashpot.
    pub fn has_dashpots(&self) -> bool {
        self.normal_damping > 0.0 || self.shear_damping > 0.0
    }

    /// Checks every field, naming `field` in the error.
    pub fn validate(&self, field: &str) -> Result<()> {
        check_positive(format!("{field}.kn"), self.kn)?;
        check_positive(format!("{field}.ks"), self.ks)?;
        check_positive(format!("{field}.tensile_strength"), self.tensile_strength)?;
        check_positive(format!("{field}.shear_strength"), self.shear_strength)?;
        check_non_negative(format!("{field}.normal_damping"), self.normal_damping)?;
        check_non_negative(format!("{field}.shear_damping"), self.shear_damping)?;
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
