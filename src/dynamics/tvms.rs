//! Where the pair stiffness of the dynamics comes from (docs/dynamics.md §8): the
//! potential-energy engine, a constant per-pair stiffness, or a constant mesh stiffness.

use crate::error::{GearError, Result};
use crate::options::options;
use crate::stiffness::crack::CrackSpec;
use crate::stiffness::tooth::RootModel;

options! {
    /// Which stiffness model `Tvms` is, by name (the data it carries aside).
    pub enum TvmsModel as "tvms" {
        PotentialEnergy = "potential_energy",
        Rectangular = "rectangular",
        Constant = "constant",
    }
}

/// Where the pair stiffness comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tvms {
    /// The potential-energy engine (stiffness module).
    PotentialEnergy(RootModel),
    /// A constant per-pair stiffness (Chaari's square-wave idealisation; tests).
    Rectangular(f64),
    /// A constant mesh stiffness equal to the healthy potential-energy mean (the linear
    /// time-invariant reference model: natural frequencies, energy and rest tests).
    Constant(RootModel),
}

impl Tvms {
    /// The model `kind` with the root model of the potential-energy engine and the pair
    /// stiffness of the rectangular model (N/m, checked whichever model is chosen, so a bad
    /// value cannot wait for the day the model is switched).
    pub fn new(kind: TvmsModel, root: RootModel, rectangular_pair_stiffness: f64) -> Result<Self> {
        let k = rectangular_pair_stiffness;
        if !(k.is_finite() && k > 0.0) {
            return Err(GearError::parameter("rectangular_pair_stiffness", k, "a finite number > 0 (N/m)"));
        }
        Ok(match kind {
            TvmsModel::PotentialEnergy => Tvms::PotentialEnergy(root),
            TvmsModel::Rectangular => Tvms::Rectangular(k),
            TvmsModel::Constant => Tvms::Constant(root),
        })
    }

    pub fn kind(&self) -> TvmsModel {
        match self {
            Tvms::PotentialEnergy(_) => TvmsModel::PotentialEnergy,
            Tvms::Rectangular(_) => TvmsModel::Rectangular,
            Tvms::Constant(_) => TvmsModel::Constant,
        }
    }

    /// Only the potential-energy engine models a cracked tooth: the rectangular and constant
    /// models have no tooth geometry to crack. Every path that combines a crack with a
    /// stiffness model (simulate, simulate_many, the stiffness curve, the Python checks)
    /// goes through here.
    pub fn check_crack(&self, crack: Option<&CrackSpec>) -> Result<()> {
        match (self.kind(), crack) {
            (TvmsModel::PotentialEnergy, _) | (_, None) => Ok(()),
            (kind, Some(_)) => Err(GearError::Unsupported {
                name: TvmsModel::PARAMETER,
                value: kind.name(),
                reason: format!("has no crack model: a crack needs tvms = '{}'", TvmsModel::PotentialEnergy.name()),
            }),
        }
    }
}
