//! Checks that tie the closed forms of seed 000 to an exact propagation of the modal
//! equations.

use crate::*;

use std::f64::consts::FRAC_PI_2;

fn uniform(depth_cm: f64) -> (Data, Structure) {
    let d = Data::default();
    let s = Structure::new(&d, Section::Depth, |_| depth_cm / 200.0).unwrap();
    (d, s)
}

#[test]
fn the_slew_is_rest_to_rest_on_its_design_model() {
    let (d, s) = uniform(3.0);
    let slew = solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, None).unwrap();
    assert_eq!(slew.switches.len(), 3);
    assert!(slew.switches.windows(2).all(|p| p[0] < p[1]) && slew.switches[2] < slew.half_time);
    // Exact propagation of the retained modes: they end at rest, the hub at theta*.
    let design = Structure {
        frequencies: s.frequencies[..3].to_vec(),
        influence: s.influence[..3].to_vec(),
        ..s.clone()
    };
    let end = end_state(&design, &slew, FRAC_PI_2, d.torque);
    assert!((end.x1 - FRAC_PI_2 / 2.0).abs() < 1e-12, "x1 = {}", end.x1);
    assert!(end.x2.abs() < 1e-12);
    for (x3, x4) in &end.modes {
        assert!(x3.abs() < 1e-12 && x4.abs() < 1e-12, "{x3} {x4}");
    }
    assert!(degradation(&design, &slew, FRAC_PI_2, d.torque) < 1e-10);
}

#[test]
fn the_shortest_of_many_solutions_is_chosen() {
    let (d, s) = uniform(3.0);
    let all = solutions(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, 1000, None);
    assert!(
        all.len() > 20,
        "dozens of solutions for a uniform 3 cm design: {}",
        all.len()
    );
    // solve() against five times its starts, on flexible and stiff designs of each
    // stiff reading: no shorter slew turns up.
    for section in [Section::Depth, Section::Width] {
        for depth_cm in [3.0, 8.0, 12.0] {
            let s = Structure::new(&d, section, |_| depth_cm / 200.0).unwrap();
            let best = solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, None).unwrap();
            let more = solutions(
                &s.frequencies[..3],
                FRAC_PI_2,
                s.inertia,
                d.torque,
                5 * STARTS,
                None,
            );
            assert!(
                (best.time() - more[0].time()).abs() < 1e-9,
                "{section:?} {depth_cm} cm: {} vs {}",
                best.time(),
                more[0].time()
            );
            assert!(best.time() > 2.0 * (FRAC_PI_2 * s.inertia / d.torque).sqrt());
        }
    }
}

#[test]
fn the_slew_time_is_continuous_in_the_design() {
    let d = Data::default();
    let times: Vec<f64> = (0..=40)
        .map(|k| {
            let h = 0.04 + 1e-5 * k as f64;
            let s = Structure::new(&d, Section::Depth, |_| h).unwrap();
            solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, None)
                .unwrap()
                .time()
        })
        .collect();
    let steps: Vec<f64> = times.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    let typical = steps.iter().sum::<f64>() / steps.len() as f64;
    assert!(steps.iter().all(|&s| s < 3.0 * typical), "a jump in {times:?}");
}

#[test]
fn the_slew_time_jumps_where_a_root_pair_is_born() {
    // The Case 2 design of models/spacecraft/problems (case3.toml starts from it), reading
    // (b): 2e-6 m more of xi1 and a shorter branch exists, born at t_1 = 0 (equations (7)
    // and (11) are even in t_1). The README's account of the stalled designs rests on it.
    let d = Data::default();
    let design = [
        0.059999999999553265,
        -0.015610384953087909,
        0.15801728656540928,
        -0.3998268090655815,
        0.25736199533699394,
        -0.1386373941757022,
    ];
    let slew = |dxi1: f64| {
        let mut xi = design;
        xi[0] += dxi1;
        let s = Structure::new(&d, Section::Width, |x| spline(&xi, x, d.length)).unwrap();
        solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, None).unwrap()
    };
    let (before, after) = (slew(0.0), slew(2e-6));
    eprintln!(
        "t_f {} s -> {} s, t_1 of the new branch {} s",
        before.time(),
        after.time(),
        after.switches[0]
    );
    assert!(before.time() - after.time() > 0.05, "{before:?} {after:?}");
    assert!(
        after.switches[0] < 0.002 && before.switches[0] > 0.1,
        "{before:?} {after:?}"
    );
    // Along the new branch t_1 grows with xi1, smoothly.
    let further = slew(1e-5);
    assert!(further.switches[0] > after.switches[0] && (further.time() - after.time()).abs() < 1e-4);
}

#[test]
fn the_bound_holds_the_simulated_error_and_is_reached_over_a_long_window() {
    let d = Data::default();
    let nominal = Structure::new(&d, Section::Depth, |_| 0.04).unwrap();
    let faulty = Structure::new(&d, Section::Depth, |_| 0.04 - 0.002).unwrap();
    let slew = solve(
        &nominal.frequencies[..3],
        FRAC_PI_2,
        nominal.inertia,
        d.torque,
        None,
    )
    .unwrap();
    let bound = degradation(&faulty, &slew, FRAC_PI_2, d.torque);
    let end = end_state(&faulty, &slew, FRAC_PI_2, d.torque);
    assert!(
        end.x2.abs() < 1e-12,
        "the rigid rate ends at zero (Proposition 2.1)"
    );
    let peak = |window: f64| {
        (0..=200_000)
            .map(|k| attitude_error(&faulty, &end, FRAC_PI_2, window * k as f64 / 200_000.0))
            .fold(0.0, f64::max)
    };
    let (short, long) = (peak(20.0), peak(2000.0));
    assert!(bound > 1e-4, "the fault matters: {bound}");
    assert!(
        short <= bound && long <= bound * (1.0 + 1e-12),
        "bound {bound}, simulated {short}, {long}"
    );
    assert!(
        long > 0.9 * bound,
        "over a long window the error nears the bound: {long} of {bound}"
    );
    // The bound of (17) is the state bound (16) of the propagated end state.
    let from_state = (end.x1 - FRAC_PI_2 / 2.0).abs()
        + end
            .modes
            .iter()
            .zip(faulty.frequencies.iter().zip(&faulty.influence))
            .map(|((x3, x4), (w, b))| (b * w).abs() * x3.hypot(*x4))
            .sum::<f64>();
    assert!(
        (from_state - bound).abs() < 1e-9 * bound,
        "{from_state} vs {bound}"
    );
}

#[test]
fn sections_and_splines_follow_their_formulas() {
    let d = Data::default();
    // (a) at h = 4 cm: flanges 5 x 0.75 cm, web 1.75 x 6.5 cm.
    let (a, i) = Section::Depth.properties(&d, 0.04);
    assert!((a - (2.0 * 0.05 * 0.0075 + 0.0175 * 0.065)).abs() < 1e-15);
    assert!((i - (0.05 * 0.08f64.powi(3) - 0.0325 * 0.065f64.powi(3)) / 12.0).abs() < 1e-15);
    // (b) and (c) have the same area and a larger or smaller stiffness.
    let (ab, ib) = Section::Width.properties(&d, 0.04);
    let (ac, ic) = Section::WidthWeak.properties(&d, 0.04);
    assert_eq!(ab, ac);
    assert!(ib > 0.0 && ic > 0.0 && ib != ic);
    // The spline is continuous with a continuous slope at L/2.
    let c = [0.02, 0.01, -0.03, 0.02, 0.05, -0.04];
    let (l, e) = (30.0, 1e-7);
    let left = |x: f64| c[0] + c[1] * x / l + c[2] * (x / l).powi(2) + c[3] * (x / l).powi(3);
    assert!((spline(&c, 15.0 + e, l) - left(15.0 + e)).abs() < 1e-9);
    let slope = |x: f64| (spline(&c, x + e, l) - spline(&c, x - e, l)) / (2.0 * e);
    assert!((slope(15.0 + 2e-5) - slope(15.0 - 2e-5)).abs() < 1e-6);
    assert!(Structure::new(&d, Section::Depth, |x| 0.02 - x / 1000.0).is_err());
}
