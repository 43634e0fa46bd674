//! One-dimensional consolidation (paper section 3.2): the settlement of the chain against
//! n F / k_n, and the degree of consolidation against Terzaghi.

mod common;

use common::*;
use serde_json::Value;

fn run_builtin(method: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let r = bridge()
        .args(["run", "consolidation", "--set"])
        .arg(format!("coupling.void_fraction={method}"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn consolidation_settles_by_n_f_over_kn_and_follows_terzaghi() {
    for method in ["divided", "centre"] {
        let s = run_builtin(method);
        let m = &s["metrics"];
        let f = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("{k} missing: {m}"));
        // 100 contacts in series (99 between particles, 1 on the floor), F = 1e-4 N,
        // k_n = 100 N/m: 1e-4 m.
        assert!((f("settlement_reference") - 1e-4).abs() < 1e-12);
        let rel = f("final_settlement") / f("settlement_reference") - 1.0;
        assert!(rel.abs() < 0.02, "{method}: settlement off by {rel}");
        // Self-weight first: sum_k k W' / k_n, W' the buoyant weight of a sphere:
        // 5050 (2650 - 998.2) pi/6 (1e-3)^3 9.81 / 100 = 4.29e-4 m (the paper's 0.4 mm).
        let w = (2650.0 - 998.2) * std::f64::consts::PI / 6.0 * 1e-9 * 9.81;
        let sw = 5050.0 * w / 100.0;
        assert!(
            (f("self_weight_settlement") / sw - 1.0).abs() < 0.02,
            "{method}: self weight {}",
            f("self_weight_settlement")
        );
        // Terzaghi, after the build-up time shift; the chain's inertia is what remains.
        let rms = f("terzaghi_rms");
        assert!(rms < 0.05, "{method}: Terzaghi RMS {rms}");
        // The excess pore pressure at the bottom builds up to near the surcharge.
        let peak = f("peak_excess_pore_pressure");
        assert!(peak > 80.0 && peak < 110.0, "{method}: peak {peak} Pa");
        // Not a stub: C_v of the same order from the drag law and from Kozeny-Carman.
        let ratio = f("cv") / f("cv_kozeny_carman");
        assert!(ratio > 0.5 && ratio < 2.0, "{method}: cv ratio {ratio}");
    }
}
