//! The criteria against the issue's runs and against flows whose energy is known.

use super::*;

/// The issue's scene (pile-wet, 3000 grains poured into water 5 mm below an open top, the
/// pour's last batch at t = 1.95 s): per output (t, fluid kinetic energy J, fluid largest
/// speed m/s, particle energy J) as `bridge run` wrote them in fluid.csv and energy.csv,
/// before the open-boundary fix (the fluid blew up) ...
const ISSUE_BEFORE: [(f64, f64, f64, f64); 14] = [
    (1.4, 1.1101e-04, 0.2347, 1.988783e-03),
    (1.5, 1.1451e-04, 0.2287, 2.093883e-03),
    (1.6, 1.1391e-04, 0.2251, 2.195244e-03),
    (1.7, 1.0977e-04, 0.2262, 2.320556e-03),
    (1.8, 1.0939e-04, 0.2202, 2.435278e-03),
    (1.9, 1.1283e-04, 0.2305, 2.525297e-03),
    (2.0, 1.1362e-04, 0.2286, 2.573749e-03),
    (2.1, 1.0561e-04, 0.2030, 1.812564e-03),
    (2.2, 1.3879e-04, 0.5571, 1.502990e-03),
    (2.3, 6.0723e-04, 0.9120, 1.374724e-03),
    (2.4, 1.5975e-03, 1.1947, 1.292425e-03),
    (2.5, 2.8957e-03, 1.4267, 1.227339e-03),
    (2.6, 3.6443e-03, 1.5437, 1.101063e-03),
    (2.7, 4.3581e-03, 1.6082, 9.409787e-04),
];

/// ... and after it (the fluid calms down).
const ISSUE_AFTER: [(f64, f64, f64, f64); 14] = [
    (1.4, 1.1771e-04, 0.2316, 1.961635e-03),
    (1.5, 1.1414e-04, 0.2263, 2.062693e-03),
    (1.6, 1.1173e-04, 0.2253, 2.178896e-03),
    (1.7, 1.1006e-04, 0.2275, 2.301195e-03),
    (1.8, 1.1177e-04, 0.2212, 2.415081e-03),
    (1.9, 1.0934e-04, 0.2228, 2.512018e-03),
    (2.0, 1.0993e-04, 0.2151, 2.588386e-03),
    (2.1, 1.0070e-04, 0.2118, 1.826009e-03),
    (2.2, 5.0465e-05, 0.1222, 1.513571e-03),
    (2.3, 3.2905e-05, 0.0819, 1.377718e-03),
    (2.4, 2.3424e-05, 0.0612, 1.296403e-03),
    (2.5, 1.8206e-05, 0.0487, 1.247562e-03),
    (2.6, 1.4982e-05, 0.0406, 1.218081e-03),
    (2.7, 1.2317e-05, 0.0344, 1.201058e-03),
];

/// The issue's domain: 60 x 60 x 70 mm, water 65 mm deep, 1 ms fluid steps.
fn issue_limits() -> Limits {
    let water = 2.34e-4 * 998.2;
    let air = (0.06 * 0.06 * 0.07 - 2.34e-4) * 1.2;
    Limits::new(9.81, 0.07, 0.06, 0.065, water + air, 1e-3)
}

fn replay(rows: &[(f64, f64, f64, f64)], particle_speed: f64) -> Result<(), Alarm> {
    let mut w = Watchdog::new(issue_limits());
    for &(t, kf, v, ep) in rows {
        w.observe(Sample {
            time: t,
            fluid_kinetic: kf,
            fluid_max_speed: v,
            fastest_cell: [4, 5, 11],
            particle_energy: ep,
            particle_max_speed: particle_speed,
            // The pour inserts a batch every 0.05 s until 1.95 s.
            driven: t <= 2.0,
        })?;
    }
    Ok(())
}

#[test]
fn limits_follow_free_fall_and_the_gravest_sloshing_mode() {
    let l = issue_limits();
    // sqrt(2 g H) over 70 mm.
    assert!((l.free_fall_speed - (2.0f64 * 9.81 * 0.07).sqrt()).abs() < 1e-12);
    // Deep water (k d = 3.4, tanh = 0.998): T -> 2 pi / sqrt(g pi / L) = 0.2776 s.
    let deep = 2.0 * std::f64::consts::PI / (9.81 * std::f64::consts::PI / 0.06f64).sqrt();
    assert!((l.window / deep - 1.0).abs() < 2e-3, "{} {deep}", l.window);
    // Shallow water (k d << 1): T -> 2 L / sqrt(g d), the wave crossing twice.
    let s = Limits::new(9.81, 0.07, 1.0, 0.001, 1.0, 1e-3);
    let shallow = 2.0 / (9.81f64 * 0.001).sqrt();
    assert!((s.window / shallow - 1.0).abs() < 1e-5, "{}", s.window);
    // The floor: 1/2 M (0.01 sqrt(2 g H))^2.
    let m = 2.34e-4 * 998.2 + (0.06 * 0.06 * 0.07 - 2.34e-4) * 1.2;
    let u = 0.01 * l.free_fall_speed;
    assert!((l.energy_floor - 0.5 * m * u * u).abs() < 1e-15);
}

#[test]
fn the_issue_blow_up_fails_at_2_4_s_on_its_kinetic_energy() {
    let a = replay(&ISSUE_BEFORE, 0.21).expect_err("the blow-up must fail the run");
    // At 2.4 s the fluid held 1.6e-3 J; the bound is 2 x (1.14e-4 J before 2.1 s +
    // 5.2e-4 J the particles gave up since) + floor = 1.28e-3 J. At 2.3 s it is not yet
    // broken: the last batches were still sinking (1.2e-3 J released since 2.0 s).
    assert_eq!(a.quantity, "fluid kinetic energy");
    assert!((a.time - 2.4).abs() < 1e-9, "{a:?}");
    assert!((a.limit - 1.283e-3).abs() < 1e-5, "{a:?}");
    assert!(a.message.contains("[4, 5, 11]") && a.message.contains("t = 2.4000"));
}

#[test]
fn the_fixed_run_passes() {
    replay(&ISSUE_AFTER, 0.21).expect("the calm fluid must pass");
    // Not armed during the pour whatever the fluid does.
    let mut loud = ISSUE_BEFORE;
    for r in loud.iter_mut().filter(|r| r.0 <= 2.0) {
        r.1 *= 100.0;
    }
    replay(&loud[..7], 0.21).expect("a pour drives the fluid");
}

#[test]
fn a_fluid_faster_than_free_fall_fails_on_its_speed() {
    // The issue's speeds with slower particles: 1.17 + 2 x 0.05 + 0.001 = 1.273 m/s, first
    // passed at 2.5 s (1.43 m/s); the energy bound broke first, at 2.4 s, so judge speed
    // alone by keeping the fluid energy at the reference level.
    let mut rows = ISSUE_BEFORE;
    for r in rows.iter_mut() {
        r.1 = 1e-4;
    }
    let a = replay(&rows, 0.05).expect_err("1.43 m/s is not gravity-driven");
    assert_eq!(a.quantity, "fluid speed");
    assert!((a.time - 2.5).abs() < 1e-9, "{a:?}");
    assert!((a.limit - (2.0f64 * 9.81 * 0.07).sqrt() - 0.101).abs() < 1e-12);
}

#[test]
fn sloshing_and_sinking_particles_do_not_fail() {
    let l = issue_limits();
    let omega = 2.0 * std::f64::consts::PI / l.window;
    // A decaying standing wave: its kinetic energy swings between 0 and a decaying peak
    // at twice the wave frequency, its total energy only falls.
    let mut w = Watchdog::new(l);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let ke = 1e-3 * (omega * t).cos().powi(2) * (-t / 0.5).exp();
        w.observe(Sample {
            time: t,
            fluid_kinetic: ke,
            particle_max_speed: 0.0,
            ..Default::default()
        })
        .unwrap_or_else(|a| panic!("sloshing at {t}: {a:?}"));
    }
    // A particle sinking from rest at terminal speed (0.17 m/s, as in the settling
    // scene) gives up m' g u per second, and the fluid it drags gains a share of it.
    let mut w = Watchdog::new(l);
    let (m, u, g) = (1.57e-6, 0.17, 9.81);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let released = m * g * u * t;
        w.observe(Sample {
            time: t,
            fluid_kinetic: 0.5 * released.min(1e-6),
            fluid_max_speed: u,
            particle_energy: -released,
            particle_max_speed: u,
            ..Default::default()
        })
        .unwrap_or_else(|a| panic!("sinking at {t}: {a:?}"));
    }
}

#[test]
fn growth_from_nothing_fails_one_window_after_the_driver() {
    let l = issue_limits();
    let mut w = Watchdog::new(l);
    // Kinetic energy doubling every 50 ms from 1e-5 J, particles at rest, a driver at 0.
    let mut failed = None;
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        let s = Sample {
            time: t,
            fluid_kinetic: 1e-5 * (t / 0.05).exp2(),
            driven: k == 0,
            ..Default::default()
        };
        if let Err(a) = w.observe(s) {
            failed = Some(a);
            break;
        }
    }
    let a = failed.expect("exponential growth must fail");
    // Armed after one window W; the bound is 2 x K(t - W) + floor, broken as soon as
    // armed: K(t)/K(t - W) = 2^(W / 0.05) = 47.
    assert_eq!(a.quantity, "fluid kinetic energy");
    assert!(a.time > l.window && a.time < l.window + 2e-3, "{a:?}");
}
