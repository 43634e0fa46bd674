//! Water leaving and re-entering through an open top (issue 15): interFoam's inletOutlet
//! for the water fraction, and the outflow the fluid reports.
//!
//! A column of water 4 x 4 x 16 mm in 1 mm cells, open at the top, its surface in the
//! middle of the top cell. A piston of particles (two square layers of 0.9 mm spheres at
//! 1 mm pitch, 32 spheres) rises into it through the floor at 20 mm/s: the particles
//! pass the fluid's closed floor, the fluid does not, so the solid volume in the column
//! grows at a known rate and pushes fluid out through the top. Then it goes back down
//! and the fluid must come back in. The coupling is the real one: divided void fraction,
//! Di Felice drag, semi-implicit, d(eps)/dt in the continuity equation.

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{self, FluidModel, FluidState, Phase};
use native_solver::coupling::exchange::{self, NativeFluid, ParticleView};
use native_solver::coupling::void_fraction::{self, VoidFractionMethod};
use native_solver::coupling::{CouplingModel, DragModel, DragTreatment};
use native_solver::math::Aabb;
use native_solver::Vec3;
use std::f64::consts::PI;

const WATER: Phase = Phase {
    density: 998.2,
    viscosity: 1e-3,
};
const AIR: Phase = Phase {
    density: 1.2,
    viscosity: 1.8e-5,
};
const R: f64 = 0.45e-3;
const SPEED: f64 = 0.02;
const DT: f64 = 1e-3;

fn column(two_phase: bool) -> FluidModel {
    let domain = Aabb::new(Vec3::zeros(), Vec3::new(0.004, 0.004, 0.016));
    use Boundary::{Open, Wall};
    FluidModel {
        grid: Grid::new(&domain, [4, 4, 16]),
        water: Some(WATER),
        air: two_phase.then_some(AIR),
        boundaries: [Wall, Wall, Wall, Wall, Wall, Open],
        gravity: Vec3::new(0.0, 0.0, -9.81),
        tolerance: 1e-12,
        pressure_solver: Default::default(),
        max_courant: 0.5,
        compression: 1.0,
        x_top: domain.max,
    }
}

/// The piston's spheres with the top layer's centres at height `z` (m).
fn piston(z: f64) -> Vec<Vec3> {
    let mut p = Vec::new();
    for layer in 0..2 {
        for j in 0..4 {
            for i in 0..4 {
                let c = |k: usize| (k as f64 + 0.5) * 1e-3;
                p.push(Vec3::new(c(i), c(j), z - layer as f64 * 1e-3));
            }
        }
    }
    p
}

/// Volume of a sphere of radius R with centre at height z above the plane z = 0: the
/// whole sphere less the cap below (pi h^2 (3R - h) / 3 with h the depth below).
fn above_floor(z: f64) -> f64 {
    let h = (R - z).clamp(0.0, 2.0 * R);
    4.0 / 3.0 * PI * R.powi(3) - PI * h * h * (3.0 * R - h) / 3.0
}

struct Run {
    /// Per fluid step: (water volume, water outflow, clipped so far).
    history: Vec<(f64, f64, f64)>,
    state: FluidState,
    /// Solid volume in the column at the end, by the cap formula.
    solid_end: f64,
}

/// Up for `up` steps, then down for `down` steps.
fn run(two_phase: bool, up: usize, down: usize) -> Run {
    let m = column(two_phase);
    let cp = CouplingModel {
        interval: 1,
        void_fraction: VoidFractionMethod::Divided,
        drag: DragModel::DiFelice,
        buoyancy: true,
        treatment: DragTreatment::SemiImplicit,
        void_fraction_min: 0.1,
        two_way: true,
        ddt_void_fraction: true,
    };
    let mut s = FluidState::new(&m, two_phase.then_some(0.0155));
    // The top layer's height at step k: fully below the floor at the start.
    let height = |k: usize| {
        let z0 = -R - 1e-6;
        let climb = k.min(up) as f64 - k.saturating_sub(up) as f64;
        z0 + SPEED * DT * climb
    };
    let radius = vec![R; 32];
    let mut history = Vec::new();
    let mut clipped = 0.0;
    for k in 0..=(up + down) {
        let pos = piston(height(k));
        let v = if k == 0 {
            0.0
        } else {
            (height(k) - height(k - 1)) / DT
        };
        let vel = vec![Vec3::new(0.0, 0.0, v); pos.len()];
        let vf = void_fraction::compute(cp.void_fraction, &m.grid, &pos, &radius, 0.1);
        if k == 0 {
            s.eps = vf.eps.clone();
            s.eps_volume = vf.eps.clone();
        } else {
            let view = ParticleView {
                pos: &pos,
                vel: &vel,
                radius: &radius,
            };
            let nf = NativeFluid {
                state: &s,
                grid: &m.grid,
            };
            let forces = exchange::particle_forces(&cp, &m, &nf, &vf, &view);
            let src = exchange::cell_sources(&cp, &m, &vf, &forces, &vel);
            cfd::advance(&m, &mut s, &vf.eps, &src, DT);
            clipped += s.last.alpha_clipped;
        }
        history.push((s.water_volume(&m), s.water_outflow, clipped));
    }
    let solid_end = piston(height(up + down))
        .iter()
        .map(|p| above_floor(p.z))
        .sum();
    Run {
        history,
        state: s,
        solid_end,
    }
}

#[test]
fn a_rising_piston_pushes_out_exactly_the_volume_it_brings_in() {
    // One phase: everything that leaves is the fluid, and what leaves is the solid volume
    // that came in (continuity to the pressure solve's tolerance, 1e-12 of the right-hand
    // side), whose exact value is the caps' formula.
    let r = run(false, 100, 0);
    let (v0, _, _) = r.history[0];
    let (v1, out, _) = *r.history.last().unwrap();
    println!(
        "outflow / solid volume brought in - 1 = {:e}",
        out / r.solid_end - 1.0
    );
    assert!(
        r.solid_end > 1.2e-8,
        "the piston entered: {:e}",
        r.solid_end
    );
    assert!(
        (out / r.solid_end - 1.0).abs() < 1e-9,
        "outflow {out:e} m^3 against the solid volume brought in {:e}",
        r.solid_end
    );
    assert!(((v1 + out) / v0 - 1.0).abs() < 1e-12);
}

#[test]
fn water_plus_outflow_is_conserved_and_air_comes_back_in() {
    // Up 2 mm (air, then air and water out of the half-full top cell), down 2 mm (the
    // fluid comes back in through the top).
    let r = run(true, 100, 100);
    let (v0, _, _) = r.history[0];
    let mut worst: f64 = 0.0;
    for &(v, out, clipped) in &r.history {
        // The flux form: sum eps alpha V changes only by the boundary fluxes (and the
        // clip to [0, 1], which is round-off here: asserted below); 1e-9 is the issue's
        // bound, round-off over 200 steps of 256 cells is about 1e-13.
        worst = worst.max(((v + out - clipped) / v0 - 1.0).abs());
    }
    println!(
        "water + outflow drift {worst:e}, water out {:e} m^3",
        r.history[100].1
    );
    assert!(worst < 1e-9, "water + outflow drifted by {worst:e}");
    let clipped = r.history.last().unwrap().2;
    assert!(clipped.abs() < 1e-12 * v0, "clipped {clipped:e} m^3");
    // Water left on the way up ...
    let top = r.history[100].1;
    assert!(top > 1e-9, "no water left: {top:e} m^3");
    // ... and none came back on the way down: what enters an open face is air, so the
    // outflow never decreases (before issue 15 the top cell's water came back in).
    for w in r.history.windows(2) {
        assert!(w[1].1 >= w[0].1 - 1e-20, "water re-entered: {:?}", w);
    }
    let a = r.state.alpha.as_ref().unwrap();
    assert!(a.iter().all(|&x| (0.0..=1.0).contains(&x)));
    let umax = r.state.max_speed(&column(true));
    println!("largest fluid speed at the end {umax:e} m/s");
}
