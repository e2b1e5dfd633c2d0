//! Unit tests of the separations (separation.rs).
use super::*;
use crate::stiffness::geometry::GearSpec;

fn paper() -> PairGeometry {
    PairGeometry::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01)).unwrap()
}

fn relief(amount: f64, length: f64, shape: ReliefShape) -> Modification {
    Modification { tip_relief: amount, tip_relief_length: length, shape, ..Modification::NONE }
}

#[test]
fn linear_long_relief_on_both_gears_sums_to_the_amount_in_the_double_zone() {
    let g = paper();
    let long = (g.contact_ratio - 1.0) * g.base_pitch;
    let m = relief(3e-6, long, ReliefShape::Linear);
    let sep = Separation::new(&g, GearSurface { modification: m, errors: None }, GearSurface { modification: m, errors: None })
        .unwrap()
        .unwrap();
    // a pair near the start at s_A + x and its partner at s_A + x + p_b, near the end
    for x in [0.1e-3, 1.0e-3, 3.0e-3] {
        let s = g.contact_start + x;
        let sum = sep.flank(0, 0, s).0 + sep.flank(0, 0, s + g.base_pitch).0;
        assert!((sum - 3e-6).abs() < 1e-18, "{sum}");
    }
    // the single-contact zone is unrelieved
    assert_eq!(sep.flank(0, 0, g.pitch_point()).0, 0.0);
    // the full amount at both ends (to the round-off of s_A + L_a - s_A)
    assert!((sep.relief(g.contact_start).0 - 3e-6).abs() < 1e-20);
    assert!((sep.relief(g.contact_end).0 - 3e-6).abs() < 1e-20);
}

#[test]
fn derivative_matches_a_central_difference() {
    let g = paper();
    let m = Modification { root_relief: 1e-6, root_relief_length: 1e-3, ..relief(4e-6, 3e-3, ReliefShape::Parabolic) };
    let table = ToothTable {
        profile_slope: vec![2e-6; 25],
        profile_form: vec![3e-6; 25],
        form_phase: vec![0.3; 25],
        form_cycles: 3.5,
        pitch_position: vec![0.0; 25],
        runout: 0.0,
        runout_phase: 0.0,
    };
    let sep = Separation::new(&g, GearSurface { modification: m, errors: Some(table) }, GearSurface { modification: m, errors: None })
        .unwrap()
        .unwrap();
    for frac in [0.05, 0.2, 0.5, 0.7, 0.95] {
        let s = g.contact_start + frac * (g.contact_end - g.contact_start);
        let h = 1e-7;
        let fd = (sep.flank(3, 0, s + h).0 - sep.flank(3, 0, s - h).0) / (2.0 * h);
        let d = sep.flank(3, 0, s).1;
        assert!((fd - d).abs() < 1e-6 * d.abs().max(1e-3), "{frac}: {fd} vs {d}");
    }
}

/// The flank separation written out from docs/real_gears.md §3: the reliefs minus each
/// tooth's profile deviation f_H (s_hat - s_hat_P) + (f_f / 2) sin(2 pi cycles s_hat + phase_k),
/// s_hat running from the start of active profile to the tip of that tooth, one sin_cos each.
fn direct(sep: &Separation, tp: usize, tw: usize, s: f64, mask: u8) -> (f64, f64) {
    let (mut e, mut de) = sep.relief_in(s, mask);
    let inv = 1.0 / sep.path;
    for (table, k, s_hat, pivot, sign) in [
        (&sep.pinion.errors, tp, (s - sep.s_a) * inv, sep.pivot_pinion, 1.0),
        (&sep.wheel.errors, tw, (sep.s_d - s) * inv, sep.pivot_wheel, -1.0),
    ] {
        if let Some(t) = table {
            let w = std::f64::consts::TAU * t.form_cycles;
            let (sin, cos) = (w * s_hat + t.form_phase[k]).sin_cos();
            e -= t.profile_slope[k] * (s_hat - pivot) + 0.5 * t.profile_form[k] * sin;
            de -= sign * (t.profile_slope[k] + 0.5 * t.profile_form[k] * w * cos) * inv;
        }
    }
    (e, de)
}

#[test]
fn turned_form_phases_give_the_flank_to_round_off() {
    let g = paper();
    let m = relief(4e-6, 3e-3, ReliefShape::Linear);
    let table = |z: usize, cycles: f64| ToothTable {
        profile_slope: (0..z).map(|k| 1e-6 * (k as f64 * 0.7).sin()).collect(),
        profile_form: (0..z).map(|k| 2e-6 + 1e-7 * k as f64).collect(),
        form_phase: (0..z).map(|k| 0.9 * k as f64).collect(),
        form_cycles: cycles,
        pitch_position: vec![0.0; z],
        runout: 0.0,
        runout_phase: 0.0,
    };
    let sep = Separation::new(
        &g,
        GearSurface { modification: m, errors: Some(table(25, 3.5)) },
        GearSurface { modification: m, errors: Some(table(30, 2.5)) },
    )
    .unwrap()
    .unwrap();
    let pb = g.base_pitch;
    let mut worst: f64 = 0.0;
    for frac in [0.0, 0.13, 0.5, 0.77, 1.0] {
        let s0 = g.contact_start + frac * pb;
        let (phases, _) = sep.sinusoids(s0, 0.0, 1.0);
        for slot in 0..2 {
            let s = s0 + slot as f64 * pb;
            let (tp, tw) = (7 + slot, 11 + 2 * slot);
            let mask = sep.relief_mask(s);
            let (e, de) = sep.flank_at(&sep.strip_profile(tp, tw, slot, pb), s, &phases, sep.relief_in(s, mask));
            let (e_ref, de_ref) = direct(&sep, tp, tw, s, mask);
            // both sum the same terms of a few um; the turned sinusoid differs by the
            // rounding of two products and an angle of a few rad: a few ulps of 1e-5 m
            worst = worst.max((e - e_ref).abs() / 1e-5).max((de - de_ref).abs() / de_ref.abs().max(1e-3));
        }
    }
    assert!(worst < 64.0 * f64::EPSILON, "{worst}");
}

#[test]
fn static_deflection_by_sorting() {
    // both pairs loaded: delta = (F + sum k e) / K
    let d = static_deflection(&[2e8, 1e8], &[0.0, 1e-6], 1000.0);
    assert!((d - (1000.0 + 100.0) / 3e8).abs() < 1e-20);
    // the second pair stays open: delta = F / k1
    let d = static_deflection(&[2e8, 1e8], &[0.0, 1e-5], 1000.0);
    assert_eq!(d, 1000.0 / 2e8);
    // no load: the smallest separation
    assert_eq!(static_deflection(&[2e8, 1e8], &[3e-6, 1e-6], 0.0), 1e-6);
    assert_eq!(static_deflection(&[0.0], &[0.0], 1.0), f64::INFINITY);
}

#[test]
fn bad_modifications_are_named() {
    let g = paper();
    let path = g.contact_end - g.contact_start;
    let bad = [
        (relief(-1e-6, 1e-3, ReliefShape::Linear), "tip_relief"),
        (relief(1e-6, 0.0, ReliefShape::Linear), "tip_relief_length"),
        (relief(1e-6, 1.01 * path, ReliefShape::Linear), "tip_relief_length"),
        (Modification { root_relief: 1e-6, root_relief_length: 1.01 * path, ..Modification::NONE }, "root_relief_length"),
        (Modification { root_relief: 1e-6, root_relief_length: 0.5 * path, ..relief(1e-6, 0.6 * path, ReliefShape::Linear) }, "tip_relief_length + root_relief_length"),
        (relief(1e-6, f64::NAN, ReliefShape::Linear), "tip_relief_length"),
    ];
    for (m, name) in bad {
        match Separation::new(&g, GearSurface { modification: m, errors: None }, GearSurface::IDEAL) {
            Err(GearError::Parameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{other:?}"),
        }
    }
    // the message gives the lengths and the path they must fit in
    let both = Modification { root_relief: 1e-6, root_relief_length: 4e-3, ..relief(1e-6, 6e-3, ReliefShape::Linear) };
    let e = Separation::new(&g, GearSurface::IDEAL, GearSurface { modification: both, errors: None }).unwrap_err().to_string();
    assert!(e.starts_with("tip_relief_length + root_relief_length = 0.006 + 0.004 = 0.01 is out of range: at most the path of contact g_alpha = "), "{e}");
    assert!(e.contains("(wheel: relief lengths"), "{e}");
    let short = ToothTable {
        profile_slope: vec![0.0; 24],
        profile_form: vec![0.0; 25],
        form_phase: vec![0.0; 25],
        form_cycles: 2.5,
        pitch_position: vec![0.0; 25],
        runout: 0.0,
        runout_phase: 0.0,
    };
    let e = Separation::new(&g, GearSurface { modification: Modification::NONE, errors: Some(short) }, GearSurface::IDEAL);
    assert!(matches!(e, Err(GearError::Parameter { name: "profile_slope", .. })));
    assert!(Separation::new(&g, GearSurface::IDEAL, GearSurface::IDEAL).unwrap().is_none());
}
