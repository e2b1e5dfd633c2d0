//! The span of a loaded static transmission error record (docs/real_gears.md §7.1): the mesh
//! periods after which every deviating or faulty tooth has met the mesh in every pairing that
//! matters, and the warning when an explicit span is shorter.

use super::crack::CrackedGear;
use super::faults::gcd;
use super::mesh::PairModel;
use super::separation::GearSurface;
use crate::error::{GearError, Result};

/// The span a caller asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Revolution {
    /// The period after which the inputs repeat (`None` in Python).
    Auto,
    /// One mesh period (`False`).
    Mesh,
    /// One pinion revolution, Z1 mesh periods (`True`).
    Pinion,
    /// The hunting period lcm(Z1, Z2) (`"hunting"`).
    Hunting,
}

impl Revolution {
    /// The named span: only `"hunting"` has a name (the others are None, False and True).
    pub fn from_name(name: &str) -> Result<Revolution> {
        match name {
            "hunting" => Ok(Revolution::Hunting),
            other => Err(GearError::Parameter {
                name: "revolution",
                value: crate::error::quoted(other),
                expected: "one of None, False, True, 'hunting'".into(),
            }),
        }
    }

    fn shown(self) -> &'static str {
        match self {
            Revolution::Auto => "None",
            Revolution::Mesh => "False",
            Revolution::Pinion => "True",
            Revolution::Hunting => "'hunting'",
        }
    }
}

fn lcm(a: usize, b: usize) -> usize {
    a / gcd(a, b) * b
}

/// Mesh periods after which a pair whose pinion teeth (wheel teeth) differ repeats: Z1, Z2,
/// or lcm(Z1, Z2) when both do.
fn repeat(z: (usize, usize), pinion: bool, wheel: bool) -> usize {
    lcm(if pinion { z.0 } else { 1 }, if wheel { z.1 } else { 1 })
}

/// The mesh periods to ask `transmission::static_transmission_error` for, and the warning
/// when an explicit `revolution` returns a record (the kernel stretches one with spalls,
/// chips or broken teeth to their period, not one with only a crack or deviations) that does
/// not cover the period after which the surfaces and faults repeat.
pub fn record_periods(model: &PairModel, pinion: &GearSurface, wheel: &GearSurface, revolution: Revolution) -> (usize, Option<String>) {
    let g = &model.geometry;
    let z = (g.pinion.spec.teeth as usize, g.wheel.spec.teeth as usize);
    let mut why: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    for (i, (surface, name)) in [(pinion, "pinion"), (wheel, "wheel")].into_iter().enumerate() {
        if surface.errors.is_some() {
            why[i].push(format!("the {name}'s tooth errors"));
        }
    }
    let side = |gear: CrackedGear| usize::from(gear == CrackedGear::Wheel);
    let label = |gear: CrackedGear| if gear == CrackedGear::Wheel { "wheel" } else { "pinion" };
    if let Some((gear, tooth)) = model.crack_tooth() {
        why[side(gear)].push(format!("the Crack on {} tooth {tooth}", label(gear)));
    }
    let mut stretched = [false, false];
    for (gear, kind, tooth) in model.faults().into_iter().flat_map(|f| f.teeth()) {
        why[side(gear)].push(format!("the {kind} on {} tooth {tooth}", label(gear)));
        stretched[side(gear)] = true;
    }
    let need = repeat(z, !why[0].is_empty(), !why[1].is_empty());
    let periods = match revolution {
        Revolution::Auto => return (need, None),
        Revolution::Mesh => 1,
        Revolution::Pinion => z.0,
        Revolution::Hunting => lcm(z.0, z.1),
    };
    let got = lcm(periods, repeat(z, stretched[0], stretched[1]));
    if got % need == 0 {
        return (periods, None);
    }
    let name = if need == z.0 {
        "a pinion revolution"
    } else if need == z.1 {
        "a wheel revolution"
    } else {
        "the hunting period lcm(Z1, Z2)"
    };
    let reasons: Vec<String> = why.concat();
    let warning = format!(
        "revolution = {} covers {got} mesh period{}, but with {} the mesh repeats only after {need} ({name}): the result \
         may miss a faulty or deviating tooth; leave revolution = None (the default) for the {need} mesh periods",
        revolution.shown(),
        if got > 1 { "s" } else { "" },
        reasons.join(" and "),
    );
    (periods, Some(warning))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stiffness::crack::{CrackSize, CrackSpec};
    use crate::stiffness::faults::{FaultKind, FaultSpec};
    use crate::stiffness::geometry::GearSpec;
    use crate::stiffness::separation::{Modification, ToothTable};
    use crate::stiffness::tooth::RootModel;

    fn model(crack: Option<CrackSpec>, faults: &[FaultSpec]) -> PairModel {
        let (p, w) = (GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01));
        PairModel::new(p, w, RootModel::Block, crack).unwrap().with_faults(faults).unwrap()
    }

    fn deviating(z: usize) -> GearSurface {
        let errors = ToothTable {
            profile_slope: vec![0.0; z],
            profile_form: vec![0.0; z],
            form_phase: vec![0.0; z],
            form_cycles: 1.0,
            pitch_position: vec![1e-6; z],
            runout: 0.0,
            runout_phase: 0.0,
        };
        GearSurface { modification: Modification::NONE, errors: Some(errors) }
    }

    #[test]
    fn the_automatic_span_is_the_period_the_inputs_repeat_after() {
        let ideal = GearSurface::IDEAL;
        let healthy = model(None, &[]);
        assert_eq!(record_periods(&healthy, &ideal, &ideal, Revolution::Auto), (1, None));
        assert_eq!(record_periods(&healthy, &deviating(25), &ideal, Revolution::Auto).0, 25);
        assert_eq!(record_periods(&healthy, &ideal, &deviating(30), Revolution::Auto).0, 30);
        assert_eq!(record_periods(&healthy, &deviating(25), &deviating(30), Revolution::Auto).0, 150);
        let crack = CrackSpec { gear: CrackedGear::Wheel, tooth: 2, angle: 0.7, size: CrackSize::Depth(1e-3) };
        assert_eq!(record_periods(&model(Some(crack), &[]), &ideal, &ideal, Revolution::Auto).0, 30);
    }

    #[test]
    fn an_explicit_span_shorter_than_that_warns_naming_the_reasons() {
        let ideal = GearSurface::IDEAL;
        let healthy = model(None, &[]);
        assert_eq!(record_periods(&healthy, &ideal, &ideal, Revolution::Hunting), (150, None));
        assert_eq!(record_periods(&healthy, &deviating(25), &ideal, Revolution::Pinion), (25, None));
        let (periods, warning) = record_periods(&healthy, &deviating(25), &deviating(30), Revolution::Pinion);
        assert_eq!(periods, 25);
        assert_eq!(
            warning.unwrap(),
            "revolution = True covers 25 mesh periods, but with the pinion's tooth errors and the wheel's tooth errors \
             the mesh repeats only after 150 (the hunting period lcm(Z1, Z2)): the result may miss a faulty or deviating \
             tooth; leave revolution = None (the default) for the 150 mesh periods"
        );
        // a broken wheel tooth stretches the record to a wheel revolution: False then covers 30 periods
        let broken = [FaultSpec { gear: CrackedGear::Wheel, tooth: 4, kind: FaultKind::Broken }];
        let (periods, warning) = record_periods(&model(None, &broken), &ideal, &ideal, Revolution::Mesh);
        assert_eq!((periods, warning), (1, None));
        let w = record_periods(&model(None, &broken), &deviating(25), &ideal, Revolution::Mesh).1.unwrap();
        assert!(w.starts_with("revolution = False covers 30 mesh periods, but with the pinion's tooth errors and the \
                               BrokenTooth on wheel tooth 4 the mesh repeats only after 150"), "{w}");
    }

    #[test]
    fn only_hunting_has_a_name() {
        assert_eq!(Revolution::from_name("hunting").unwrap(), Revolution::Hunting);
        assert_eq!(
            Revolution::from_name("yes").unwrap_err().to_string(),
            "revolution = 'yes' is out of range: one of None, False, True, 'hunting'"
        );
    }
}
