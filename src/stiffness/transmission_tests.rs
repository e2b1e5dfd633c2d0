//! Unit tests of the loaded static transmission error (transmission.rs).
use super::*;
use crate::stiffness::crack::{CrackSize, CrackSpec, CrackedGear};
use crate::stiffness::geometry::GearSpec;
use crate::stiffness::separation::{ReliefShape, ToothTable};
use crate::stiffness::tooth::RootModel;

fn paper(crack: Option<CrackSpec>) -> PairModel {
    PairModel::new(GearSpec::standard(25, 2e-3, 0.02, 0.01), GearSpec::standard(30, 2e-3, 0.02, 0.01), RootModel::Block, crack)
        .unwrap()
}

fn long_relief(model: &PairModel, amount: f64, shape: ReliefShape) -> GearSurface {
    let g = &model.geometry;
    let m = Modification {
        tip_relief: amount,
        tip_relief_length: (g.contact_ratio - 1.0) * g.base_pitch,
        shape,
        ..Modification::NONE
    };
    GearSurface { modification: m, errors: None }
}

fn ideal(model: &PairModel, torque: f64, npm: i64, periods: i64) -> TransmissionError {
    static_transmission_error(model, GearSurface::IDEAL, GearSurface::IDEAL, torque, npm, periods).unwrap()
}

#[test]
fn unmodified_te_is_force_over_mesh_stiffness_and_linear_in_torque() {
    let model = paper(None);
    let te = ideal(&model, 20.0, 200, 1);
    let k = crate::stiffness::mesh::mesh_stiffness(&model, 200).unwrap();
    for i in 0..200 {
        // sum of two pairs' stiffness in one order or the other: a few ulps
        assert!((te.te[i] * k.total[i] / te.force - 1.0).abs() < 1e-14, "{i}");
    }
    let double = ideal(&model, 40.0, 200, 1);
    for i in 0..200 {
        assert!((double.te[i] / te.te[i] - 2.0).abs() < 1e-14);
    }
    // the numbers of docs/real_gears.md §7 for this k(s) and grid (docs/real_gears.md §7), within 0.5 %
    assert!((te.peak_to_peak() / 1.4577e-6 - 1.0).abs() < 5e-3, "{}", te.peak_to_peak());
    assert!((te.mean() / 2.3957e-6 - 1.0).abs() < 5e-3, "{}", te.mean());
    assert!((te.force - 851.34).abs() < 0.01);
    // at entry the entering pair's share is k(s_A) / K
    assert!((te.load_share[0] - 0.4133).abs() < 5e-4, "{}", te.load_share[0]);
    assert!(te.unloaded.iter().all(|u| !u));
}

#[test]
fn long_linear_relief_unloads_the_entering_pair() {
    let model = paper(None);
    let s = long_relief(&model, 3e-6, ReliefShape::Linear);
    let te = static_transmission_error(&model, s.clone(), s, 20.0, 200, 1).unwrap();
    // At entry the entering pair stands open by C_a and its partner, at the highest point
    // of single contact, by 0; F / k_1 = 3.313 um exceeds C_a, so both carry:
    // delta = (F + k_0 C_a) / (k_0 + k_1), share k_0 (delta - C_a) / F.
    let g = &model.geometry;
    let k = model.components(&[g.contact_start, g.contact_start + g.base_pitch], false).unwrap().total;
    let delta = (te.force + k[0] * 3e-6) / (k[0] + k[1]);
    assert!((te.te[0] / delta - 1.0).abs() < 1e-12, "{} vs {delta}", te.te[0]);
    assert!((te.load_share[0] - k[0] * (delta - 3e-6) / te.force).abs() < 1e-9, "{}", te.load_share[0]);
    // docs/real_gears.md §7: p-p 0.1768 um on this grid (0.173 independently): 5 %
    assert!((te.peak_to_peak() / 0.1768e-6 - 1.0).abs() < 0.05, "{}", te.peak_to_peak());
    for i in 0..200 {
        let sum: f64 = te.load_share[2 * i..2 * i + 2].iter().sum();
        assert!((sum - 1.0).abs() < 1e-12);
    }
}

#[test]
fn no_load_gives_the_smallest_separation() {
    let model = paper(None);
    let g = &model.geometry;
    for (shape, fraction) in [(ReliefShape::Linear, 0.5), (ReliefShape::Parabolic, 0.25)] {
        let s = long_relief(&model, 3e-6, shape);
        let te = static_transmission_error(&model, s.clone(), s, 0.0, 200, 1).unwrap();
        // min(e1, e2) peaks at C_a/2 (linear) or C_a/4 (parabolic) mid double zone; the
        // grid misses that peak by at most one step along the path at slope C_a/L_a
        let slope = 3e-6 / ((g.contact_ratio - 1.0) * g.base_pitch);
        let step = g.base_pitch / 200.0;
        let ptp = te.peak_to_peak();
        assert!(ptp <= fraction * 3e-6 * (1.0 + 1e-12) && ptp >= fraction * 3e-6 - slope * step, "{ptp}");
        assert!(te.te.iter().cloned().fold(f64::INFINITY, f64::min) == 0.0);
        // shares in the limit F -> 0+ sum to 1
        assert!((te.load_share[0] + te.load_share[1] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn runout_shifts_the_te_and_keeps_the_shares() {
    let model = paper(None);
    let table = |runout: f64, phase: f64, z: usize| ToothTable {
        profile_slope: vec![0.0; z],
        profile_form: vec![0.0; z],
        form_phase: vec![0.0; z],
        form_cycles: 2.5,
        pitch_position: vec![0.0; z],
        runout,
        runout_phase: phase,
    };
    let p = GearSurface { modification: Modification::NONE, errors: Some(table(5e-6, 0.3, 25)) };
    let w = GearSurface { modification: Modification::NONE, errors: Some(table(2e-6, 1.1, 30)) };
    let with = static_transmission_error(&model, p, w, 20.0, 50, 25).unwrap();
    let without = ideal(&model, 20.0, 50, 25);
    for i in 0..with.te.len() {
        let theta = with.angle[i];
        let shift = 5e-6 * (theta + 0.3).sin() + 2e-6 * (theta * 25.0 / 30.0 + 1.1).sin();
        assert!((with.te[i] - without.te[i] - shift).abs() < 1e-18, "{i}");
    }
    for (a, b) in with.load_share.iter().zip(&without.load_share) {
        assert!((a - b).abs() < 1e-9);
    }
}

#[test]
fn a_crack_raises_the_te_only_where_its_tooth_meshes() {
    let crack = CrackSpec { gear: CrackedGear::Pinion, tooth: 3, angle: 45f64.to_radians(), size: CrackSize::Depth(1e-3) };
    let model = paper(Some(crack));
    let cracked = ideal(&model, 20.0, 40, 25);
    let healthy = ideal(&paper(None), 20.0, 40, 1);
    let slots = cracked.slots;
    for i in 0..cracked.te.len() {
        let holds = (0..slots).any(|j| cracked.pinion_tooth[i * slots + j] == 3);
        if holds {
            assert!(cracked.te[i] > healthy.te[i % 40]);
        } else {
            assert_eq!(cracked.te[i], healthy.te[i % 40]);
        }
    }
}

#[test]
fn a_torque_in_n_mm_is_named_with_the_fix() {
    let g = paper(None).geometry;
    assert_eq!(implausible_torque("torque", 20.0, &g), None);
    let w = implausible_torque("torque", 20e3, &g).unwrap();
    assert!(w.starts_with("torque = 20000.0 N m loads the teeth with 4.26e+07 N/m of face width, above 1e+07 N/m"), "{w}");
    assert!(w.ends_with("is it in N mm? pass 20"), "{w}");
}

#[test]
fn no_stiffness_is_unloaded() {
    let mut share = [1.0, 1.0];
    assert_eq!(solve_position(&[0.0, 0.0], &[0.0, 1e-6], 100.0, &mut share), f64::INFINITY);
    assert_eq!(share, [0.0, 0.0]);
    // at no load the pair at the smallest separation takes it all, even where k e / k
    // rounds below e
    let k = 1.8100123e8;
    let e = (1..5000).map(|j| j as f64 * 1.1e-9).find(|e| k * e / k != *e).unwrap();
    assert_eq!(solve_position(&[k, 2e8], &[e, 1e-6], 0.0, &mut share), k * e / k);
    assert_eq!(share, [1.0, 0.0]);
    let (lo, hi, mean) = finite_stats(&[1.0, f64::INFINITY, 3.0]);
    assert_eq!((lo, hi, mean), (1.0, 3.0, 2.0));
    assert!(finite_stats(&[f64::INFINITY]).0.is_nan());
}

#[test]
fn slices_are_extra_springs_and_nothing_touching_is_nan() {
    use crate::stiffness::faults::{FaultKind, FaultSpec};
    // a full-width pit 20 um deep beside a pair open by 10 um: that pair touches first,
    // the pit strip once delta > 20 um; delta = (F + sum k e) / K over both
    let (mut share, mut springs) = ([0.0; 2], [Vec::new(), Vec::new(), Vec::new()]);
    let pit = Slices { intact: 0.0, pit: 1.0, depth: 20e-6 };
    let d = solve_slices(&[2e8, 1e8], &[0.0, 1e-5], &[pit, Slices::HEALTHY], 3000.0, &mut share, &mut springs);
    assert!((d - 8000.0 / 3e8).abs() < 1e-20, "{d}");
    assert!((share[0] - 2e8 * (d - 20e-6) / 3000.0).abs() < 1e-14 && (share[0] + share[1] - 1.0).abs() < 1e-14);
    // a broken tooth: NaN (and unloaded) where its pair alone would carry, the rest finite
    let broken = FaultSpec { gear: CrackedGear::Pinion, tooth: 2, kind: FaultKind::Broken };
    let te = ideal(&paper(None).with_faults(&[broken]).unwrap(), 20.0, 200, 1);
    assert_eq!(te.angle.len(), 5000); // one mesh period asked for, the faults' period given
    let gaps = te.unloaded.iter().filter(|&&u| u).count();
    assert!(gaps == 73 || gaps == 74, "{gaps}");
    assert!((0..5000).all(|i| te.te[i].is_nan() == te.unloaded[i]));
    assert!(te.unloaded_warning().unwrap().contains(&format!("{gaps} of 5000 positions")));
    assert!(te.peak_to_peak().is_finite() && ideal(&paper(None), 20.0, 200, 1).unloaded_warning().is_none());
}

#[test]
fn the_map_matches_single_solutions() {
    let model = paper(None);
    let s = long_relief(&model, 3e-6, ReliefShape::Linear);
    let (ptp, mean) =
        statistics_map(&model, &GearSurface::IDEAL, &GearSurface::IDEAL, &[Modification::NONE, s.modification], &[10.0, 20.0], 100, 1)
            .unwrap();
    let one = static_transmission_error(&model, s.clone(), s, 20.0, 100, 1).unwrap();
    assert_eq!(ptp[3], one.peak_to_peak());
    assert_eq!(mean[3], one.mean());
    assert!((ptp[1] / ptp[0] - 2.0).abs() < 1e-12);
}

#[test]
fn bad_inputs_are_named() {
    let model = paper(None);
    let name = |r: Result<TransmissionError>| match r {
        Err(GearError::Parameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let run = |t: f64, n: i64, p: i64| static_transmission_error(&model, GearSurface::IDEAL, GearSurface::IDEAL, t, n, p);
    assert_eq!(name(run(-1.0, 200, 1)), "torque");
    assert_eq!(name(run(f64::NAN, 200, 1)), "torque");
    assert_eq!(name(run(20.0, 1, 1)), "points_per_mesh");
    assert_eq!(name(run(20.0, -5, 1)), "points_per_mesh");
    assert_eq!(name(run(20.0, 200_000, 1)), "points_per_mesh");
    let map = |t: &[f64], m: &[Modification]| statistics_map(&model, &GearSurface::IDEAL, &GearSurface::IDEAL, m, t, 100, 1);
    assert_eq!(map(&[], &[Modification::NONE]).unwrap_err().to_string(), "torques = [] is out of range: at least one torque (N m)");
    assert_eq!(
        map(&[20.0], &[]).unwrap_err().to_string(),
        "modifications = [] is out of range: at least one modification (None for unmodified teeth)"
    );
    assert_eq!(name(run(20.0, 100_000, 150)), "points_per_mesh");
    assert_eq!(name(run(20.0, 200, 0)), "periods");
    assert!(check_design_torque(0.0).is_err() && check_design_torque(20.0).is_ok());
}

#[test]
fn relief_design_bounds_default_to_the_long_relief_and_name_bad_caps() {
    let pair = &paper(None).geometry;
    let path = pair.contact_end - pair.contact_start;
    let (length, amount, warnings) = relief_design_bounds(pair, None, None).unwrap();
    assert_eq!((length, amount), ((pair.contact_ratio - 1.0) * pair.base_pitch, None));
    assert!(warnings.is_empty());
    assert_eq!(relief_design_bounds(pair, Some(path), Some(3e-6)).unwrap(), (path, Some(3e-6), vec![]));
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY, 3.0] {
        let e = relief_design_bounds(pair, Some(bad), None).unwrap_err().to_string();
        assert!(e.starts_with(&format!("max_length = {} is out of range: a length 0 < max_length <= g_alpha = ", real(bad))), "{e}");
    }
    for bad in [0.0, -2e-6, f64::NAN, f64::INFINITY] {
        let e = relief_design_bounds(pair, None, Some(bad)).unwrap_err().to_string();
        assert_eq!(e, format!("max_relief = {} is out of range: a finite number > 0 (m)", real(bad)));
    }
    let (_, _, w) = relief_design_bounds(pair, None, Some(5e-3)).unwrap();
    assert!(w.len() == 1 && w[0].starts_with("max_relief = 0.005 m is more than 5 % of the module (0.002 m)"), "{w:?}");
}
