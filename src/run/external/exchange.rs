//! The exchange between LIGGGHTS and bridgeInterFoam, the way CFDEMcoupling sits between
//! them. Every `coupling.interval` DEM steps:
//! 1. LIGGGHTS' particle state comes back through `write_dump` (sorted by id on one rank,
//!    a file per rank joined by id on several: [`super::dump`]);
//! 2. bridge computes the void fraction, the particle forces and the cell sources with the
//!    same coupling code as the native solver (native_solver::coupling);
//! 3. bridgeInterFoam advances one fluid step with eps, Ksl, Us and fExp, and hands back U,
//!    p, p_rgh and alpha (FIFO handshake, raw float64 files; none at the first exchange:
//!    the fluid starts at the particles' void fraction);
//! 4. the forces go to LIGGGHTS as per-atom sets appended to atomfile variables (`next`):
//!    F = F_explicit + beta (u_f - v), evaluated by `fix addforce` every DEM step with the
//!    particle's current velocity (semi-implicit drag; beta = 0 for explicit drag).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use native_solver::cfd::FluidState;
use native_solver::coupling::exchange::{self, Balance, CellFields, ParticleForces, ParticleView};
use native_solver::coupling::void_fraction::{self, VoidFraction};
use native_solver::coupling::DragTreatment;
use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::Vec3;

use super::driver::OnSignal;
use super::dump::Atoms;
use super::error::{Engine, EngineError};
use super::input;
use super::openfoam::FoamDriver;
use crate::output::fluid::native_cells;

/// The per-atom quantities handed to LIGGGHTS, in the order of the atomfile variables.
pub const COUPLING_VARS: [&str; 7] = ["cb", "cux", "cuy", "cuz", "cfx0", "cfy0", "cfz0"];

/// The coupling section appended to the LIGGGHTS input.
pub fn coupling_section() -> String {
    let mut s = String::from(
        "\n# bridge coupling: per-atom fluid forces, one set appended per exchange (next)\n",
    );
    for v in COUPLING_VARS {
        let _ = writeln!(s, "variable {v} atomfile coupling/{v}.txt");
    }
    for (a, c) in ["x", "y", "z"].iter().zip(["cux", "cuy", "cuz"]) {
        let _ = writeln!(s, "variable cf{a} atom v_cf{a}0+v_cb*(v_{c}-v{a})");
    }
    s.push_str("fix bridge_fluid all addforce v_cfx v_cfy v_cfz\n");
    s
}

/// Appends one set of per-atom values to each atomfile in `dir`/coupling.
pub fn append_sets(dir: &Path, ids: &[u64], values: [&[f64]; 7]) -> std::io::Result<()> {
    use std::io::Write;
    for (name, vals) in COUPLING_VARS.iter().zip(values) {
        let mut text = format!("{}\n", ids.len());
        for (id, v) in ids.iter().zip(vals) {
            let _ = writeln!(text, "{} {v:e}", id + input::ID_OFFSET);
        }
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(format!("coupling/{name}.txt")))?;
        f.write_all(text.as_bytes())?;
        f.flush()?;
    }
    Ok(())
}

/// The fluid side of an external run: OpenFOAM and the coupling state between exchanges.
pub struct FluidSide {
    pub fc: FluidCoupling,
    pub foam: Option<FoamDriver>,
    /// The fields OpenFOAM handed back last (the initial fields before its first step).
    pub fields: CellFields,
    /// The void fraction the fluid got last.
    pub fluid_eps: Vec<f64>,
    /// The particle-side void fraction of the last exchange.
    pub last_vf: Option<VoidFraction>,
    /// The forces handed to the particles at the last exchange.
    pub handed: ParticleForces,
    /// The momentum balance of the last exchange's cell sources against the particle
    /// forces (native_solver::coupling::exchange::balance, as the native solver), and the
    /// worst relative error so far (summary.json `exchange_balance_error`, both modes).
    pub balance: Option<Balance>,
    pub worst_balance_error: f64,
    pub cfd_steps: u64,
    pub seconds_openfoam: f64,
    pub seconds_exchange: f64,
}

impl FluidSide {
    pub fn new(fc: FluidCoupling) -> Self {
        let native = FluidState::new(&fc.fluid, fc.water_level);
        let fields = native_cells(&fc.fluid, &native);
        let n = fc.fluid.grid.cells();
        Self {
            fc,
            foam: None,
            fields,
            fluid_eps: vec![1.0; n],
            last_vf: None,
            handed: ParticleForces::default(),
            balance: None,
            worst_balance_error: 0.0,
            cfd_steps: 0,
            seconds_openfoam: 0.0,
            seconds_exchange: 0.0,
        }
    }

    /// The particle-side void fraction and the fluid's void fraction field of `a`.
    pub fn void_fractions(&self, a: &Atoms) -> (VoidFraction, Vec<f64>) {
        let c = &self.fc.coupling;
        let g = &self.fc.fluid.grid;
        let vf = void_fraction::compute(c.void_fraction, g, &a.pos, &a.radius, c.void_fraction_min);
        let eps = void_fraction::fluid_field(
            c.void_fraction,
            c.two_way,
            g,
            &a.pos,
            &a.radius,
            c.void_fraction_min,
            &vf,
        );
        (vf, eps)
    }

    /// One exchange at the particles' state `a` (`k` = exchanges so far): the fluid steps
    /// unless this is the first exchange, and the forces for the next interval are written
    /// for LIGGGHTS into `work`/coupling. Async for the fluid step's wait (the exchange
    /// step's one `block_on`, engine.rs), which answers a signal as `on` says; the coupling
    /// arithmetic itself is plain code.
    pub async fn exchange(
        &mut self,
        k: u64,
        a: &Atoms,
        work: &Path,
        on: OnSignal,
    ) -> Result<(), EngineError> {
        let te = Instant::now();
        let view = ParticleView {
            pos: &a.pos,
            vel: &a.vel,
            radius: &a.radius,
        };
        let (vf, eps) = self.void_fractions(a);
        let (c, m) = (&self.fc.coupling, &self.fc.fluid);
        let before = exchange::particle_forces(c, m, &self.fields, &vf, &view);
        self.seconds_exchange += te.elapsed().as_secs_f64();
        if k > 0 {
            self.fluid_step(k, &vf, eps, &before, &a.vel, on).await?;
        } else {
            self.fluid_eps = eps;
        }
        let te = Instant::now();
        let (c, m) = (&self.fc.coupling, &self.fc.fluid);
        self.handed = match c.treatment {
            DragTreatment::Explicit => before,
            DragTreatment::SemiImplicit => {
                exchange::particle_forces(c, m, &self.fields, &vf, &view)
            }
        };
        self.write_forces(&a.id, work)
            .map_err(|source| EngineError::Write {
                what: "LIGGGHTS coupling files",
                source,
            })?;
        self.last_vf = Some(vf);
        self.seconds_exchange += te.elapsed().as_secs_f64();
        Ok(())
    }

    /// The cell sources of the forces `before`, and one OpenFOAM step with them.
    async fn fluid_step(
        &mut self,
        k: u64,
        vf: &VoidFraction,
        eps: Vec<f64>,
        before: &ParticleForces,
        vel: &[Vec3],
        on: OnSignal,
    ) -> Result<(), EngineError> {
        let te = Instant::now();
        let (c, m) = (&self.fc.coupling, &self.fc.fluid);
        let src = exchange::cell_sources(c, m, vf, before, vel);
        if c.two_way {
            // Against the fields the sources act on (before this step), as natively.
            let b = exchange::balance(m, &self.fields, &src, before);
            self.worst_balance_error = self.worst_balance_error.max(b.relative_error());
            self.balance = Some(b);
        }
        let n = m.grid.cells();
        let ksl = if src.k.is_empty() {
            vec![0.0; n]
        } else {
            src.k.clone()
        };
        let us: Vec<Vec3> = (0..n)
            .map(|c| {
                if !src.k.is_empty() && src.k[c] > 0.0 {
                    src.k_up[c] / src.k[c]
                } else {
                    Vec3::zeros()
                }
            })
            .collect();
        let f_exp: Vec<Vec3> = if src.f_particles.is_empty() {
            vec![Vec3::zeros(); n]
        } else {
            src.f_particles.iter().map(|f| -f).collect()
        };
        self.fluid_eps = eps;
        self.seconds_exchange += te.elapsed().as_secs_f64();
        let tf = Instant::now();
        let foam = self
            .foam
            .as_mut()
            .ok_or(EngineError::NotRunning(Engine::OpenFoam))?;
        self.fields = foam
            .step_on(k, &self.fluid_eps, &ksl, &us, &f_exp, on)
            .await?;
        self.seconds_openfoam += tf.elapsed().as_secs_f64();
        self.cfd_steps += 1;
        Ok(())
    }

    /// The handed forces as the seven atomfile sets.
    pub fn write_forces(&self, ids: &[u64], work: &Path) -> std::io::Result<()> {
        let h = &self.handed;
        let semi = self.fc.coupling.treatment == DragTreatment::SemiImplicit;
        let nb = h.beta.len();
        let beta: Vec<f64> = if semi { h.beta.clone() } else { vec![0.0; nb] };
        let comp = |k: usize, v: &[Vec3]| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
        let explicit: Vec<Vec3> = (0..nb)
            .map(|i| {
                if semi {
                    h.buoyancy[i]
                } else {
                    h.buoyancy[i] + h.drag[i]
                }
            })
            .collect();
        let u = &h.u_fluid;
        let (ux, uy, uz) = (comp(0, u), comp(1, u), comp(2, u));
        let (fx, fy, fz) = (comp(0, &explicit), comp(1, &explicit), comp(2, &explicit));
        append_sets(work, ids, [&beta, &ux, &uy, &uz, &fx, &fy, &fz])
    }
}
