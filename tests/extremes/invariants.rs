//! What every corner that runs must show, measured from its run folder against the
//! definitions (docs/extremes.md has the reasoning):
//! - **finite**: every number of energy.csv, fluid.csv, trace.csv and particles_final.csv;
//! - **bounded kinetic energy**: the box is closed to the particles and the fluid is at rest
//!   at the start, so the kinetic energy of particles and fluid together can never exceed
//!   what the scene can release: K_p(0) + sum m_p g (z_p(0) - r_p) (every particle falling
//!   to the floor) + (rho_w + rho_a) g V_s H (the water and air displaced by the solids
//!   falling through the whole height H; the water surface falls by at most V_s / A). The
//!   tolerance, 1% of the bound, covers the time integration's energy error (velocity
//!   Verlet's is of order (omega dt)^2 of the elastic energy, at most 1e-2 of it at the
//!   safe step) and nothing else: a blow-up exceeds the bound by orders of magnitude;
//! - **water volume**: |V(t) - V(0) + outflow(t)| <= 1e-6 V(0). The VOF update is in flux
//!   form (each face's flux leaves one cell and enters the next), so only the divergence the
//!   pressure solve leaves (relative residual 1e-10 a solve) and the clipping of the water
//!   fraction to [0, 1] change it; 1e-6 is 1e4 fluid steps of both at their largest;
//! - **momentum exchange**: |F_particles - F_cells| / max(|F_particles|, |F_cells|) of the
//!   last exchange (summary.json `exchange_balance_error`) <= 1e-9: both sums hold the same
//!   terms in another order, so only round-off (1e-16 per term, a few hundred terms)
//!   separates them.

use std::path::Path;

use serde_json::Value;

use super::common::Csv;

/// The measured invariants of a finished run.
#[derive(Clone, Debug, Default)]
pub struct Measured {
    pub status: String,
    pub error: String,
    pub non_finite: Vec<String>,
    pub kinetic_max: f64,
    pub kinetic_bound: f64,
    pub water_drift: f64,
    pub balance: f64,
    pub wall_seconds: f64,
    pub bed_void_fraction: f64,
    pub substeps_max: f64,
}

pub const ENERGY_TOL: f64 = 1e-2;
pub const WATER_TOL: f64 = 1e-6;
pub const BALANCE_TOL: f64 = 1e-9;

impl Measured {
    /// What breaks an invariant (empty: all hold).
    pub fn violations(&self) -> Vec<String> {
        let mut v = Vec::new();
        if self.status != "completed" {
            v.push(format!("status {} ({})", self.status, self.error));
        }
        if !self.non_finite.is_empty() {
            v.push(format!("non-finite: {}", self.non_finite.join(", ")));
        }
        let bounded = self.kinetic_max <= self.kinetic_bound * (1.0 + ENERGY_TOL);
        if !bounded {
            v.push(format!(
                "kinetic energy {:.4e} J above the bound {:.4e} J",
                self.kinetic_max, self.kinetic_bound
            ));
        }
        let conserved = self.water_drift <= WATER_TOL;
        if !conserved {
            v.push(format!("water volume drift {:.3e}", self.water_drift));
        }
        let balanced = self.balance <= BALANCE_TOL;
        if self.balance.is_nan() {
            v.push(
                "exchange balance not reported (exchange_balance_error missing from summary.json)"
                    .into(),
            );
        } else if !balanced {
            v.push(format!("exchange balance error {:.3e}", self.balance));
        }
        v
    }
}

fn numbers_finite(path: &Path, skip: &[&str], bad: &mut Vec<String>) {
    let Ok(text) = std::fs::read_to_string(path) else {
        return;
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    for (row, line) in lines.enumerate() {
        for (col, x) in line.split(',').enumerate() {
            let name = header.get(col).copied().unwrap_or("?");
            // An empty field is one the engine does not report (external mode's elastic
            // energy, say), not a non-finite value.
            if skip.contains(&name) || x.is_empty() {
                continue;
            }
            if !x.parse::<f64>().is_ok_and(f64::is_finite) {
                let file = path.file_name().unwrap().to_string_lossy();
                bad.push(format!("{file} row {} {name} = {x}", row + 1));
                return;
            }
        }
    }
}

/// The bound of the module doc, from the scene the run wrote.
pub fn kinetic_bound(scene: &Value) -> f64 {
    let g = 9.81;
    let rho = scene["materials"]["m"]["density"].as_f64().unwrap();
    let h = scene["domain"]["max"][2].as_f64().unwrap();
    let (mut e, mut solid) = (0.0, 0.0);
    for p in scene["particles"].as_array().unwrap() {
        let r = 0.5 * p["diameter"].as_f64().unwrap();
        let v = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let m = rho * v;
        let z = p["position"][2].as_f64().unwrap();
        let u2: f64 = (0..3)
            .map(|k| p["velocity"][k].as_f64().unwrap_or(0.0).powi(2))
            .sum();
        e += 0.5 * m * u2 + m * g * (z - r);
        solid += v;
    }
    let phase = |n: &str| {
        scene["fluid"]["phases"][n]["density"]
            .as_f64()
            .unwrap_or(0.0)
    };
    e + (phase("water") + phase("air")) * g * solid * h
}

/// Reads a finished run folder.
pub fn measure(dir: &Path) -> Measured {
    let summary: Value = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let scene: Value = std::fs::read_to_string(dir.join("scene.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let metric = |k: &str| summary["metrics"][k].as_f64().unwrap_or(f64::NAN);
    let mut m = Measured {
        status: summary["status"].as_str().unwrap_or("missing").into(),
        error: summary["error"].as_str().unwrap_or("").into(),
        balance: metric("exchange_balance_error"),
        wall_seconds: summary["wall_seconds"].as_f64().unwrap_or(f64::NAN),
        ..Default::default()
    };
    numbers_finite(&dir.join("energy.csv"), &[], &mut m.non_finite);
    numbers_finite(&dir.join("fluid.csv"), &[], &mut m.non_finite);
    numbers_finite(&dir.join("trace.csv"), &[], &mut m.non_finite);
    numbers_finite(
        &dir.join("particles_final.csv"),
        &["material"],
        &mut m.non_finite,
    );
    if m.status == "missing" || !m.non_finite.is_empty() {
        m.kinetic_max = f64::NAN;
        return m;
    }
    let energy = Csv::read(&dir.join("energy.csv"));
    let fluid = Csv::read(&dir.join("fluid.csv"));
    // Columns an engine leaves empty count as zero (not reported).
    let num = |t: &Csv, r: usize, c: &str| t.rows[r][t.col(c)].parse::<f64>().unwrap_or(0.0);
    for r in 0..energy.rows.len() {
        let kp = num(&energy, r, "translational") + num(&energy, r, "rotational");
        let kf = if r < fluid.rows.len() {
            num(&fluid, r, "kinetic_energy")
        } else {
            0.0
        };
        m.kinetic_max = m.kinetic_max.max(kp + kf);
    }
    m.kinetic_bound = kinetic_bound(&scene);
    let v0 = fluid.f(0, "water_volume");
    for r in 0..fluid.rows.len() {
        let d = fluid.f(r, "water_volume") - v0 + num(&fluid, r, "water_outflow");
        m.water_drift = m.water_drift.max(if v0 > 0.0 { d.abs() / v0 } else { 0.0 });
        m.substeps_max = m.substeps_max.max(num(&fluid, r, "substeps"));
    }
    let probes = Csv::read(&dir.join("probes.csv"));
    m.bed_void_fraction = (0..probes.rows.len())
        .map(|r| num(&probes, r, "voidfraction"))
        .fold(f64::INFINITY, f64::min);
    m
}
