//! Scales shared between quantities: the three components of a velocity, and the pressure
//! at every probe.
//!
//! A component's own largest value is a poor scale where the motion is along another axis:
//! a sphere settling straight down has vx and vy of round-off size (1e-10 m/s in one code,
//! 1e-17 in the other), and a difference of 1e-10 m/s over a scale of 1e-10 m/s reads as
//! 100%. The components of a particle's velocity (`trace.ID.{vx,vy,vz}`) and of the fluid's
//! at a probe (`probe.NAME.{ux,uy,uz}`) therefore share one scale, the largest of the three
//! components' own: a difference is then measured against how fast that particle or that
//! fluid moves. Likewise a probe near the water surface sees a pressure of a few pascals
//! against the column's kilopascal at the bottom: `probe.*.p` share one scale, the largest
//! pressure at any probe, and `probe.*.p_rgh` theirs. Positions, the other probe fields
//! and scalars keep their own scale.

use super::Diff;

/// The group whose scale a quantity shares: its vector by prefix ("trace.7", "probe.top")
/// for a velocity component, "probe.p" or "probe.p_rgh" for a probe's pressure.
fn group_of(quantity: &str) -> Option<String> {
    let (prefix, field) = quantity.rsplit_once('.')?;
    match (prefix.split('.').next()?, field) {
        ("trace", "vx" | "vy" | "vz") | ("probe", "ux" | "uy" | "uz") => Some(prefix.into()),
        ("probe", "p" | "p_rgh") => Some(format!("probe.{field}")),
        _ => None,
    }
}

/// Gives each velocity component its vector's scale and each probe pressure the largest
/// at any probe, and recomputes their relative differences.
pub fn share(diffs: &mut [Diff]) {
    let mut scales: std::collections::HashMap<String, f64> = Default::default();
    for d in diffs.iter() {
        if let Some(g) = group_of(&d.quantity) {
            let s = scales.entry(g).or_insert(0.0);
            *s = s.max(d.scale);
        }
    }
    for d in diffs.iter_mut() {
        let Some(&scale) = group_of(&d.quantity).and_then(|g| scales.get(&g)) else {
            continue;
        };
        if scale > d.scale {
            d.scale = scale;
            d.max_rel = d.max_abs / scale;
            d.rms_rel = d.rms_abs / scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::diff;
    use super::*;

    #[test]
    fn a_round_off_component_is_measured_against_the_speed() {
        // Settling straight down: vz reaches -0.6 m/s; vx is round-off in both codes.
        let vz: Vec<_> = (0..10)
            .map(|k| (k as f64, -0.06 * k as f64, -0.06 * k as f64))
            .collect();
        let vx: Vec<_> = (0..10).map(|k| (k as f64, 1e-10, -6e-17)).collect();
        let z: Vec<_> = (0..10).map(|k| (k as f64, 1e-3, 2e-3)).collect();
        let mut d = vec![
            diff("trace.1.vx", "time", &vx).unwrap(),
            diff("trace.1.vz", "time", &vz).unwrap(),
            diff("trace.1.z", "time", &z).unwrap(),
            diff("trace.2.vx", "time", &vx).unwrap(),
        ];
        assert!(d[0].max_rel > 0.99, "alone, vx differs by its whole scale");
        share(&mut d);
        // vx against the particle's speed, 0.54 m/s: (1e-10 + 6e-17) / 0.54.
        assert!((d[0].max_rel - (1e-10 + 6e-17) / 0.54).abs() < 1e-20);
        assert_eq!(d[0].scale, d[1].scale);
        // Positions keep their own scale; another particle's components are not shared.
        assert!((d[2].max_rel - 0.5).abs() < 1e-15);
        assert!(d[3].max_rel > 0.99);
    }

    #[test]
    fn probe_pressures_share_the_column_scale() {
        let top: Vec<_> = (0..5).map(|k| (k as f64, 10.0, -13.0)).collect();
        let bottom: Vec<_> = (0..5).map(|k| (k as f64, 1239.0, 1252.0)).collect();
        let mut d = vec![
            diff("probe.top.p", "time", &top).unwrap(),
            diff("probe.bottom.p", "time", &bottom).unwrap(),
            diff("probe.top.alpha", "time", &top).unwrap(),
        ];
        share(&mut d);
        assert!((d[0].max_rel - 23.0 / 1252.0).abs() < 1e-15);
        assert!((d[1].max_rel - 13.0 / 1252.0).abs() < 1e-15);
        assert!(
            (d[2].max_rel - 23.0 / 13.0).abs() < 1e-15,
            "alpha keeps its own scale"
        );
    }
}
