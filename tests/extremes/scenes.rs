//! The scenes of the extremes matrix: a small closed box (6 x 6 x 12 mm) with a dense bed of
//! 1 mm spheres (face-centred cubic, touching: void fraction 0.26 inside it) under water, and
//! two free spheres that start on cell faces and cross them; or, for cells of 20 diameters,
//! a 20 x 20 x 40 mm box with four free spheres. Every setting of a corner is a field of
//! [`Corner`]; [`Corner::scene`] writes the scene JSON.

use serde_json::{json, Value};

pub const D: f64 = 0.001;

/// One corner of the matrix: the base scene with these settings.
#[derive(Clone, Debug)]
pub struct Corner {
    pub name: String,
    pub youngs_modulus: f64,
    pub density: f64,
    pub viscosity: f64,
    /// Cells per axis of the 6 mm box (x, y; z twice that).
    pub cells: u32,
    pub void_fraction: &'static str,
    pub interval: u64,
    pub treatment: &'static str,
    /// FCC unit cells in the bed's height (0: no bed).
    pub layers: u32,
    /// Air only: a density ratio of 2500 with 3000 kg/m^3 particles.
    pub air_only: bool,
    /// The 20 mm box with cells of 20 diameters.
    pub wide: bool,
    /// Velocity of the first free sphere (m/s, along x): the particle Reynolds number.
    pub shot: f64,
    /// DEM steps to run (the end time is steps x dt, at most `end_max`).
    pub steps: u64,
    pub end_max: f64,
}

impl Corner {
    pub fn base(name: &str) -> Self {
        Self {
            name: name.into(),
            youngs_modulus: 5e6,
            density: 2650.0,
            viscosity: 1e-3,
            cells: 3,
            void_fraction: "divided",
            interval: 50,
            treatment: "semi_implicit",
            layers: 1,
            air_only: false,
            wide: false,
            shot: 0.05,
            steps: 4000,
            end_max: 0.02,
        }
    }

    /// The density of the fluid the particles sit in.
    pub fn fluid_density(&self) -> f64 {
        if self.air_only {
            1.2
        } else {
            998.2
        }
    }

    /// The scene with time step `dt`.
    pub fn scene(&self, dt: f64) -> Value {
        let (l, h) = if self.wide {
            (0.02, 0.04)
        } else {
            (0.006, 0.012)
        };
        let mut ps = if self.wide {
            Vec::new()
        } else {
            fcc_bed(l, self.layers)
        };
        let n = ps.len() as u64;
        let free = |id: u64, p: [f64; 3], v: [f64; 3]| json!({"id": id, "position": p, "velocity": v, "diameter": D, "material": "m"});
        // On cell faces and edges of every grid of the matrix (multiples of 1 mm, and 10 mm).
        ps.push(free(n + 1, [0.002, 0.002, 0.006], [self.shot, 0.0, 0.0]));
        ps.push(free(n + 2, [0.003, 0.003, 0.008], [0.0, -0.05, 0.0]));
        if self.wide {
            ps.push(free(n + 3, [0.01, 0.01, 0.02], [0.0, 0.0, 0.0]));
            ps.push(free(n + 4, [0.01, 0.015, 0.03], [0.0, 0.0, -0.1]));
        }
        let water = json!({"density": 998.2, "viscosity": self.viscosity});
        let air = json!({"density": 1.2, "viscosity": 1.8e-5});
        let mut fluid = if self.air_only {
            json!({"phases": {"air": air}})
        } else {
            json!({"phases": {"water": water, "air": air}, "water_level": 0.75 * h})
        };
        let cells = if self.wide { 1 } else { self.cells };
        fluid["cells"] = json!([cells, cells, 2 * cells]);
        // A probe in the bed: its void fraction shows the dense corner.
        fluid["probes"] = json!([{"name": "bed", "position": [0.5 * l, 0.5 * l, 0.0007]}]);
        let end = (self.steps as f64 * dt).min(self.end_max);
        json!({
            "name": "extremes",
            "gravity": [0, 0, -9.81],
            "domain": {"min": [0, 0, 0], "max": [l, l, h]},
            "time": {"dt": dt, "end": end, "output_interval": end / 10.0},
            "materials": {"m": {"density": self.density, "youngs_modulus": self.youngs_modulus,
                "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.5, "rolling_friction": 0.0}},
            "contact": {"model": "hertz"},
            "walls": [{"type": "domain", "material": "m"}],
            "particles": ps,
            "trace": [n + 1, n + 2],
            "output": {"vtk": false},
            "fluid": fluid,
            "coupling": {"interval": self.interval, "void_fraction": self.void_fraction,
                "drag_treatment": self.treatment}
        })
    }
}

/// Touching spheres on a face-centred cubic lattice (cube side sqrt(2) d, widened by 1e-6
/// so that round-off never makes an overlap), `layers` cubes high, filling an l x l floor.
fn fcc_bed(l: f64, layers: u32) -> Vec<Value> {
    let a = 2f64.sqrt() * D * (1.0 + 1e-6);
    let r = 0.5 * D * (1.0 + 1e-6);
    let offsets = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let n = (l / a) as i64 + 2;
    let mut pts: Vec<[f64; 3]> = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..2 * layers as i64 {
                for o in &offsets {
                    let p = [
                        r + (i as f64 + o[0]) * a,
                        r + (j as f64 + o[1]) * a,
                        r + (k as f64 + o[2]) * a,
                    ];
                    let inside = p[0] <= l - r && p[1] <= l - r && p[2] <= layers as f64 * a;
                    let known = pts
                        .iter()
                        .any(|q| (0..3).all(|c| (q[c] - p[c]).abs() < 1e-12));
                    if inside && !known {
                        pts.push(p);
                    }
                }
            }
        }
    }
    pts.iter()
        .enumerate()
        .map(|(k, p)| json!({"id": k + 1, "position": p, "diameter": D, "material": "m"}))
        .collect()
}
