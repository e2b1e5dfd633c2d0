//! String options: each enum is declared once, next to the kernel type it selects, with
//! `options!`, which gives it its names (`NAMES`), `FromStr` and `parse_as`. A bad name is a
//! `GearError::Choice` that lists the valid names. `TABLE` collects every option under the
//! parameter name the Python API uses, so Python reads its choices from here.

/// Declares a fieldless enum whose variants are spelled by the given strings:
///
/// ```ignore
/// options! {
///     /// Doc.
///     pub enum Load as "load" { Balanced = "balanced", Viscous = "viscous" }
/// }
/// ```
///
/// `"load"` is the parameter name used by `FromStr` and in error messages.
macro_rules! options {
    ($(#[$meta:meta])* $vis:vis enum $name:ident as $param:literal {
        $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)?
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        $vis enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $name {
            /// The parameter this option is passed as.
            pub const PARAMETER: &'static str = $param;
            /// Every valid name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The name of this variant.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }

            /// Parses `value`, naming `parameter` in the error (for an option passed under
            /// another name than `PARAMETER`).
            pub fn parse_as(parameter: &'static str, value: &str) -> $crate::error::Result<Self> {
                match value {
                    $($text => Ok($name::$variant),)+
                    _ => Err($crate::error::GearError::choice(parameter, value, Self::NAMES)),
                }
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::error::GearError;
            fn from_str(value: &str) -> $crate::error::Result<Self> {
                Self::parse_as(Self::PARAMETER, value)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}
pub(crate) use options;

use crate::dynamics::batch::MethodChoice;
use crate::dynamics::params::{DeadZone, FrictionSplit, LeverRadius, Load, MeshDamping};
use crate::dynamics::simulate::TvmsModel;
use crate::signal::bands::Domain;
use crate::signal::cwt::{Normalization, WaveletFamily};
use crate::signal::envelope::EnvelopeKind;
use crate::signal::spectrum::Window;
use crate::stiffness::crack::{CrackedGear, MeasuredFrom};
use crate::stiffness::separation::ReliefShape;
use crate::stiffness::tooth::RootModel;

/// Every string option: (parameter, valid names).
pub const TABLE: &[(&str, &[&str])] = &[
    (MeshDamping::PARAMETER, MeshDamping::NAMES),
    (FrictionSplit::PARAMETER, FrictionSplit::NAMES),
    (DeadZone::PARAMETER, DeadZone::NAMES),
    (LeverRadius::PARAMETER, LeverRadius::NAMES),
    (Load::PARAMETER, Load::NAMES),
    (TvmsModel::PARAMETER, TvmsModel::NAMES),
    (RootModel::PARAMETER, RootModel::NAMES),
    (MethodChoice::PARAMETER, MethodChoice::NAMES),
    (CrackedGear::PARAMETER, CrackedGear::NAMES),
    (MeasuredFrom::PARAMETER, MeasuredFrom::NAMES),
    (Window::PARAMETER, Window::NAMES),
    (WaveletFamily::PARAMETER, WaveletFamily::NAMES),
    (Normalization::PARAMETER, Normalization::NAMES),
    (ReliefShape::PARAMETER, ReliefShape::NAMES),
    (EnvelopeKind::PARAMETER, EnvelopeKind::NAMES),
    (Domain::PARAMETER, Domain::NAMES),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::GearError;

    #[test]
    fn names_round_trip_and_bad_names_list_the_choices() {
        for name in Load::NAMES {
            let load: Load = name.parse().unwrap();
            assert_eq!(load.name(), *name);
        }
        let e = "sqrtt".parse::<MeshDamping>().unwrap_err();
        assert_eq!(e, GearError::choice("mesh_damping", "sqrtt", MeshDamping::NAMES));
        assert_eq!(e.to_string(), "mesh_damping = 'sqrtt' is not one of 'proportional', 'constant', 'sqrt'");
        assert!(matches!(RootModel::parse_as("root", "x"), Err(GearError::Choice { name: "root", .. })));
    }

    #[test]
    fn every_parameter_appears_once() {
        let mut names: Vec<_> = TABLE.iter().map(|(p, _)| *p).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), TABLE.len());
        assert!(TABLE.iter().all(|(_, n)| !n.is_empty()));
    }
}
