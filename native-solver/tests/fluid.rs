//! The fluid solver and the coupling bookkeeping against independent numbers.

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{self, FluidModel, FluidState, Phase, Sources};
use native_solver::coupling::exchange::{self, NativeFluid, ParticleView};
use native_solver::coupling::void_fraction::overlap::sphere_box_volume;
use native_solver::coupling::void_fraction::{self, VoidFractionMethod};
use native_solver::coupling::{CouplingModel, DragModel, DragTreatment};
use native_solver::math::Aabb;
use native_solver::Vec3;
use std::f64::consts::PI;

const WATER: Phase = Phase {
    density: 998.2,
    viscosity: 9.982e-4,
};
const AIR: Phase = Phase {
    density: 1.2,
    viscosity: 1.78e-5,
};

fn model(n: [usize; 3], size: [f64; 3], boundaries: [Boundary; 6], two_phase: bool) -> FluidModel {
    let domain = Aabb::new(Vec3::zeros(), Vec3::new(size[0], size[1], size[2]));
    FluidModel {
        grid: Grid::new(&domain, n),
        water: Some(WATER),
        air: two_phase.then_some(AIR),
        boundaries,
        gravity: Vec3::new(0.0, 0.0, -9.81),
        tolerance: 1e-10,
        pressure_solver: Default::default(),
        max_courant: 0.5,
        compression: 1.0,
        x_top: domain.max,
    }
}

use Boundary::{Open, Wall};

#[test]
fn water_at_rest_under_air_stays_at_rest_with_hydrostatic_pressure() {
    // 10 x 6 x 20 mm, water to 12.5 mm (the 13th layer is half full), open top.
    let m = model(
        [10, 6, 20],
        [0.01, 0.006, 0.02],
        [Wall, Wall, Wall, Wall, Wall, Open],
        true,
    );
    let level = 0.0125;
    let mut s = FluidState::new(&m, Some(level));
    let eps = vec![1.0; m.grid.cells()];
    for _ in 0..1000 {
        cfd::advance(&m, &mut s, &eps, &Sources::default(), 1e-3);
    }
    let umax = s.max_speed(&m);
    assert!(umax < 1e-6, "fluid at rest moved: |U| = {umax:e} m/s");
    // p = rho_a g (top - level) + rho_w g (level - z) in the water (0.1%).
    let g = 9.81;
    let mut worst: f64 = 0.0;
    for c in 0..m.grid.cells() {
        let z = m.grid.centre(m.grid.coords(c)).z;
        if z < level - m.grid.h[2] {
            let exact = AIR.density * g * (0.02 - level) + WATER.density * g * (level - z);
            worst = worst.max((s.p[c] - exact).abs() / exact);
        }
    }
    assert!(worst < 1e-3, "hydrostatic pressure off by {worst:e}");
    // The interface stayed where it was (alpha untouched by a flow that does not exist).
    let a = s.alpha.as_ref().unwrap();
    let half = m.grid.idx([5, 3, 12]);
    assert!(
        (a[half] - 0.5).abs() < 1e-9,
        "interface cell alpha {}",
        a[half]
    );
}

#[test]
fn dam_break_in_a_closed_box_conserves_water_and_keeps_alpha_bounded() {
    // 20 x 1 x 20 mm closed box, a water column 8 mm wide and 12 mm high at the left.
    let m = model([20, 1, 20], [0.02, 0.001, 0.02], [Wall; 6], true);
    let mut s = FluidState::new(&m, Some(0.0));
    {
        let a = s.alpha.as_mut().unwrap();
        for (c, x) in a.iter_mut().enumerate() {
            let [i, _, k] = m.grid.coords(c);
            *x = if i < 8 && k < 12 { 1.0 } else { 0.0 };
        }
    }
    let eps = vec![1.0; m.grid.cells()];
    let v0 = s.water_volume(&m);
    let (mut lo, mut hi, mut clipped) = (0.0f64, 1.0f64, 0.0f64);
    for _ in 0..400 {
        cfd::advance(&m, &mut s, &eps, &Sources::default(), 2e-4);
        let a = s.alpha.as_ref().unwrap();
        lo = a.iter().cloned().fold(lo, f64::min);
        hi = a.iter().cloned().fold(hi, f64::max);
        clipped += s.last.alpha_clipped.abs();
    }
    let v1 = s.water_volume(&m);
    // The flux form conserves to round-off; the projection leaves 1e-10 of divergence.
    assert!(
        ((v1 - v0) / v0).abs() < 1e-10,
        "water volume changed by {:e}",
        (v1 - v0) / v0
    );
    assert!(lo >= 0.0 && hi <= 1.0, "alpha out of bounds: [{lo}, {hi}]");
    assert!(clipped < 1e-12 * v0, "clipping removed {clipped:e} m^3");
    // Not a stub: the front ran out along the floor (t = 0.08 s, front speed ~ sqrt(2 g h)).
    let a = s.alpha.as_ref().unwrap();
    let front = (0..20)
        .rev()
        .find(|&i| a[m.grid.idx([i, 0, 0])] > 0.5)
        .unwrap();
    assert!(front >= 14, "the water front is at cell {front}");
    assert!(s.max_speed(&m) > 0.1);
}

fn sphere(r: f64) -> f64 {
    4.0 / 3.0 * PI * r * r * r
}

/// Independent quadrature: the sphere part inside a box that holds the centre is star-
/// shaped from it, V = 1/3 int min(R, ray length to the box)^3 dOmega, by the midpoint rule
/// in (cos theta, phi).
fn ray_volume(c: [f64; 3], r: f64, lo: [f64; 3], hi: [f64; 3], n: usize) -> f64 {
    let mut v = 0.0;
    let dmu = 2.0 / n as f64;
    let dphi = 2.0 * PI / n as f64;
    for a in 0..n {
        let mu = -1.0 + (a as f64 + 0.5) * dmu;
        let st = (1.0 - mu * mu).sqrt();
        for b in 0..n {
            let phi = (b as f64 + 0.5) * dphi;
            let d = [st * phi.cos(), st * phi.sin(), mu];
            let mut t = r;
            for k in 0..3 {
                if d[k] > 0.0 {
                    t = t.min((hi[k] - c[k]) / d[k]);
                } else if d[k] < 0.0 {
                    t = t.min((lo[k] - c[k]) / d[k]);
                }
            }
            v += t * t * t / 3.0;
        }
    }
    v * dmu * dphi
}

#[test]
fn divided_overlaps_are_exact_across_faces_edges_and_corners() {
    let r = 0.4;
    let (lo, hi) = ([0.0; 3], [1.0; 3]);
    // Across one face, two faces (an edge), three faces (a corner).
    for c in [
        [0.5, 0.5, 0.13],
        [0.5, 0.21, 0.13],
        [0.87, 0.21, 0.13],
        [0.95, 0.95, 0.02],
    ] {
        let exact = sphere_box_volume(c, r, lo, hi);
        let quad = ray_volume(c, r, lo, hi, 1500);
        // Midpoint rule on a kinked integrand: about 1e-6 relative at n = 1500.
        assert!(
            ((exact - quad) / quad).abs() < 2e-6,
            "centre {c:?}: exact {exact} quadrature {quad}"
        );
    }
    // A single cut: the spherical cap formula, pi h^2 (3R - h) / 3.
    let h = 0.4 - 0.13;
    let cap = PI * h * h * (3.0 * r - h) / 3.0;
    let outside = sphere_box_volume([0.5, 0.5, 0.13], r, [-1.0, -1.0, -1.0], [2.0, 2.0, 0.0]);
    assert!(((outside - cap) / cap).abs() < 1e-13, "{outside} {cap}");
    // Symmetric splits: a centre on a corner puts 1/8 in each of the 8 cells.
    let grid = Grid::new(&Aabb::new(Vec3::zeros(), Vec3::repeat(4.0)), [4, 4, 4]);
    let vf = void_fraction::compute(
        VoidFractionMethod::Divided,
        &grid,
        &[Vec3::new(2.0, 2.0, 2.0)],
        &[0.6],
        0.0,
    );
    for (cell, w) in vf.weights.of(0) {
        assert!((w - 0.125).abs() < 1e-14, "cell {cell}: weight {w}");
    }
    assert_eq!(vf.weights.of(0).count(), 8);
}

fn scattered(n: usize, size: f64, d: f64) -> (Vec<Vec3>, Vec<f64>, Vec<Vec3>) {
    // A reproducible scatter (no overlaps needed for bookkeeping).
    let mut x = 0.123456789f64;
    let mut next = || {
        x = (x * 9301.0 + 0.49297).fract();
        x
    };
    let mut pos = Vec::new();
    let mut rad = Vec::new();
    let mut vel = Vec::new();
    for _ in 0..n {
        pos.push(Vec3::new(
            d + (size - 2.0 * d) * next(),
            d + (size - 2.0 * d) * next(),
            d + (size - 2.0 * d) * next(),
        ));
        rad.push(0.5 * d * (0.6 + 0.8 * next()));
        vel.push(Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.1);
    }
    (pos, rad, vel)
}

#[test]
fn weights_sum_to_one_and_the_exchange_balances() {
    let m = model(
        [6, 5, 7],
        [0.006, 0.005, 0.007],
        [Wall, Wall, Wall, Wall, Wall, Open],
        false,
    );
    let (pos, rad, vel) = scattered(80, 0.005, 0.0008);
    let mut fs = FluidState::new(&m, None);
    // A non-uniform flow so that drag differs from particle to particle.
    for a in 0..3 {
        for (f, u) in fs.u[a].iter_mut().enumerate() {
            *u = 0.01 * ((f * 7 + a * 3) % 11) as f64 / 11.0;
        }
    }
    for method in [VoidFractionMethod::Centre, VoidFractionMethod::Divided] {
        let vf = void_fraction::compute(method, &m.grid, &pos, &rad, 0.05);
        for k in 0..pos.len() {
            let s: f64 = vf.weights.of(k).map(|(_, w)| w).sum();
            assert!(
                (s - 1.0).abs() < 1e-12,
                "{method:?} particle {k}: weights sum to {s}"
            );
        }
        // Solid volume is conserved by the spreading.
        let solid: f64 = vf.solid.iter().sum();
        let total: f64 = rad.iter().map(|&r| sphere(r)).sum();
        assert!(((solid - total) / total).abs() < 1e-12);
        for treatment in [DragTreatment::Explicit, DragTreatment::SemiImplicit] {
            let cp = CouplingModel {
                interval: 10,
                void_fraction: method,
                drag: DragModel::DiFelice,
                buoyancy: true,
                treatment,
                void_fraction_min: 0.05,
                two_way: true,
                ddt_void_fraction: true,
            };
            let view = ParticleView {
                pos: &pos,
                vel: &vel,
                radius: &rad,
            };
            let nf = NativeFluid {
                state: &fs,
                grid: &m.grid,
            };
            let forces = exchange::particle_forces(&cp, &m, &nf, &vf, &view);
            let src = exchange::cell_sources(&cp, &m, &vf, &forces, &vel);
            let b = exchange::balance(&m, &nf, &src, &forces);
            let exact =
                treatment == DragTreatment::Explicit || method == VoidFractionMethod::Centre;
            if exact {
                assert!(
                    b.relative_error() < 1e-12,
                    "{method:?} {treatment:?}: {:?}",
                    b
                );
            }
            assert!(b.on_particles.norm() > 0.0);
        }
    }
}
