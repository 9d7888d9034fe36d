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
    let d = Data::default();
    let s = Structure::new(&d, Section::Width, |_| 0.015).unwrap();
    let slew = solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque).unwrap();
    // A uniform 3 cm reading (b): five switches per half, two more than the three-switch form of Ref. 26 has.
    assert_eq!(slew.switches.len(), 5, "{slew:?}");
    assert!(slew.switches.windows(2).all(|p| p[0] < p[1]) && slew.switches[4] < slew.half_time);
    assert!(slew.switches[0] > 0.0);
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
fn no_root_of_the_three_switch_equations_is_shorter() {
    let (d, s) = uniform(3.0);
    let all = solutions(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, 1000);
    assert!(
        all.len() > 20,
        "dozens of solutions for a uniform 3 cm design: {}",
        all.len()
    );
    // Every root is a rest-to-rest slew, so none may beat the time-optimal one; where the
    // optimum has three switches per half it is the shortest root.
    let mut three = 0;
    for section in [Section::Depth, Section::Width] {
        for depth_cm in [3.0, 5.0, 8.0, 10.0, 12.0] {
            let s = Structure::new(&d, section, |_| depth_cm / 200.0).unwrap();
            let best = solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque).unwrap();
            let roots = solutions(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque, 20_000);
            let shortest = roots[0].time();
            assert!(
                best.time() <= shortest + 1e-9,
                "{section:?} {depth_cm} cm: {} vs a root {shortest}",
                best.time()
            );
            if best.switches.len() == 3 {
                three += 1;
                assert!((best.time() - shortest).abs() < 1e-9, "{section:?} {depth_cm} cm");
                for (a, b) in best.switches.iter().zip(&roots[0].switches) {
                    assert!((a - b).abs() < 1e-7, "{best:?} {:?}", roots[0]);
                }
            }
            assert!(best.time() > 2.0 * (FRAC_PI_2 * s.inertia / d.torque).sqrt());
        }
    }
    assert!(three > 0, "some optima have the three-switch form");
}

#[test]
fn without_flexible_modes_the_slew_is_the_rigid_bang_bang() {
    let (d, s) = uniform(5.0);
    let slew = solve(&[], FRAC_PI_2, s.inertia, d.torque).unwrap();
    assert!(slew.switches.is_empty());
    assert!((slew.half_time - (FRAC_PI_2 * s.inertia / d.torque).sqrt()).abs() < 1e-12 * slew.half_time);
    assert!(solve(&[1.0, f64::NAN], FRAC_PI_2, s.inertia, d.torque).is_err());
    assert!(solve(&[1.0], -1.0, s.inertia, d.torque).is_err());
}

#[test]
fn the_slew_time_is_continuous_in_the_design() {
    let d = Data::default();
    let times: Vec<f64> = (0..=40)
        .map(|k| {
            let h = 0.04 + 1e-5 * k as f64;
            let s = Structure::new(&d, Section::Depth, |_| h).unwrap();
            solve(&s.frequencies[..3], FRAC_PI_2, s.inertia, d.torque)
                .unwrap()
                .time()
        })
        .collect();
    let steps: Vec<f64> = times.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    let typical = steps.iter().sum::<f64>() / steps.len() as f64;
    assert!(steps.iter().all(|&s| s < 3.0 * typical), "a jump in {times:?}");
}

#[test]
fn the_slew_time_is_continuous_where_the_switching_structure_changes() {
    // At this design (reading (b)) a root pair of the three-switch equations (7), (11) is
    // born at t_1 = 0 as xi1 grows (the equations are even in t_1), and the shortest
    // root jumps by 0.05 s. The time-optimal slew changes its structure there instead,
    // from four switches per half to three, and its time moves by microseconds.
    let d = Data::default();
    let design = [
        0.059999999999553265,
        -0.015610384953087909,
        0.15801728656540928,
        -0.3998268090655815,
        0.25736199533699394,
        -0.1386373941757022,
    ];
    let freqs = |dxi1: f64| {
        let mut xi = design;
        xi[0] += dxi1;
        let s = Structure::new(&d, Section::Width, |x| spline(&xi, x, d.length)).unwrap();
        (s.frequencies[..3].to_vec(), s.inertia)
    };
    let slews: Vec<Slew> = (-5..=5)
        .map(|k| {
            let (w, j) = freqs(1e-6 * k as f64);
            solve(&w, FRAC_PI_2, j, d.torque).unwrap()
        })
        .collect();
    let counts: Vec<usize> = slews.iter().map(|s| s.switches.len()).collect();
    assert_eq!((counts[0], counts[10]), (4, 3), "{counts:?}");
    for p in slews.windows(2) {
        let step = (p[1].time() - p[0].time()).abs();
        assert!(step < 5e-6, "{} -> {} s", p[0].time(), p[1].time());
    }
    let shortest_root = |dxi1: f64| {
        let (w, j) = freqs(dxi1);
        solutions(&w, FRAC_PI_2, j, d.torque, 4000)[0].time()
    };
    assert!(shortest_root(-5e-6) - shortest_root(5e-6) > 0.05);
}

#[test]
fn the_bound_holds_the_simulated_error_and_is_reached_over_a_long_window() {
    let d = Data::default();
    let nominal = Structure::new(&d, Section::Depth, |_| 0.04).unwrap();
    let faulty = Structure::new(&d, Section::Depth, |_| 0.04 - 0.002).unwrap();
    let slew = solve(&nominal.frequencies[..3], FRAC_PI_2, nominal.inertia, d.torque).unwrap();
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
