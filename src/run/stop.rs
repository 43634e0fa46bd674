//! The scene's `stop` criterion: the run ends before `time.end` once the kinetic energy of
//! the particles in a region is below a threshold (docs/scene-format.md, `stop`).
//!
//! A total over every particle rarely serves a sandpile: particles that fell off the panel
//! keep rolling wherever they landed (shared notes on small piles), so the usual region is
//! `"panel"`: the centres above the plane of the first `disc` wall and within its radius
//! (the pile, and whatever is still in the hopper or falling onto it). The check runs at every
//! output from `min_time` on, and not before a pour's last particle is due, and never on an
//! empty region (nothing there is not a pile at rest). Every output's figure goes to
//! `stop.csv`, so a user can see how far the run was from its threshold.

use std::io::Write;
use std::path::{Path, PathBuf};

use native_solver::Vec3;
use serde_json::json;

use super::checkpoint;
use super::engine::{Control, Observer};
use super::error::RunError;
use crate::output::frame::Frame;
use crate::output::summary::Summary;
use crate::scene::format::{RegionSpec, Scene, Stop, StopRegion, StopRegionName, WallSpec};
use crate::scene::v3;

/// What `ended_by` says when this criterion ended the run.
pub const ENDED_BY: &str = "stop.kinetic_energy_below";

/// Which particle centres are measured.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    All,
    /// Above the plane through `origin` normal to `up`, within `radius` of its axis.
    Over {
        origin: Vec3,
        up: Vec3,
        radius: f64,
    },
    Box {
        min: Vec3,
        max: Vec3,
    },
    Cylinder {
        center: Vec3,
        axis: Vec3,
        radius: f64,
        height: f64,
    },
}

impl Region {
    /// The scene's region; None when it names the panel and the scene has no `disc` (the
    /// scene check refuses that).
    pub fn of(scene: &Scene, r: &StopRegion) -> Option<Region> {
        Some(match r {
            StopRegion::Named(StopRegionName::All) => Region::All,
            StopRegion::Named(StopRegionName::Panel) => {
                let (center, normal, radius) = scene.walls.iter().find_map(|w| match w {
                    WallSpec::Disc {
                        center,
                        normal,
                        radius,
                        ..
                    } => Some((v3(center), v3(normal), *radius)),
                    _ => None,
                })?;
                let mut up = normal.normalize();
                if up.dot(&v3(&scene.gravity)) > 0.0 {
                    up = -up;
                }
                Region::Over {
                    origin: center,
                    up,
                    radius,
                }
            }
            StopRegion::Shape(RegionSpec::Box { min, max }) => Region::Box {
                min: v3(min),
                max: v3(max),
            },
            StopRegion::Shape(RegionSpec::Cylinder {
                center,
                axis,
                radius,
                height,
            }) => Region::Cylinder {
                center: v3(center),
                axis: v3(axis).normalize(),
                radius: *radius,
                height: *height,
            },
        })
    }

    pub fn contains(&self, x: &Vec3) -> bool {
        match self {
            Region::All => true,
            Region::Over { origin, up, radius } => {
                let d = x - origin;
                let w = d.dot(up);
                w >= 0.0 && (d - up * w).norm() <= *radius
            }
            Region::Box { min, max } => (0..3).all(|k| x[k] >= min[k] && x[k] <= max[k]),
            Region::Cylinder {
                center,
                axis,
                radius,
                height,
            } => {
                let d = x - center;
                let h = d.dot(axis);
                (0.0..=*height).contains(&h) && (d - axis * h).norm() <= *radius
            }
        }
    }
}

/// The kinetic energy (translational + rotational, solid spheres of the material densities)
/// of the particles whose centres lie in `region`, and their number.
pub fn region_energy(f: &Frame, region: &Region, density: &[f64]) -> (f64, usize) {
    let p = &f.particles;
    let (mut e, mut n) = (0.0, 0);
    for k in 0..p.len() {
        if !region.contains(&p.pos[k]) {
            continue;
        }
        let r = p.radius[k];
        let m = density[p.material[k] as usize] * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        e += 0.5 * m * (p.vel[k].norm_squared() + 0.4 * r * r * p.omega[k].norm_squared());
        n += 1;
    }
    (e, n)
}

/// The observer: checks the criterion at every output and writes stop.csv.
pub struct KineticStop {
    threshold: f64,
    /// The first time the criterion may end the run: min_time, or a pour's last due time.
    from: f64,
    /// None when the scene names the panel and has none (the scene check refuses that).
    region: Option<Region>,
    density: Vec<f64>,
    csv: Option<std::io::BufWriter<std::fs::File>>,
    dir: PathBuf,
    last: (f64, usize),
}

impl KineticStop {
    /// The scene's criterion (None without `stop`); `materials` in the engine's order.
    pub fn new(scene: &Scene, materials: &[String], out: &Path) -> Option<Self> {
        let stop = scene.stop.as_ref()?;
        Some(Self {
            threshold: stop.kinetic_energy_below,
            from: earliest(scene, stop),
            region: Region::of(scene, &stop.region),
            density: materials
                .iter()
                .map(|m| scene.materials.get(m).map_or(0.0, |m| m.density))
                .collect(),
            csv: None,
            dir: out.to_path_buf(),
            last: (f64::NAN, 0),
        })
    }

    fn write(&mut self, t: f64, n: usize, e: f64) -> std::io::Result<()> {
        if self.csv.is_none() {
            let f = std::fs::File::create(self.dir.join("stop.csv"))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "time,particles,kinetic_energy")?;
            self.csv = Some(w);
        }
        let w = self.csv.as_mut().expect("opened");
        writeln!(w, "{t},{n},{e}")?;
        w.flush()
    }
}

/// min_time, or the time a pour's last particle is due when that is later.
pub fn earliest(scene: &Scene, stop: &Stop) -> f64 {
    let pour_end = scene.pour.as_ref().map_or(0.0, |p| {
        p.start + (p.count.saturating_sub(1)) as f64 / p.rate
    });
    stop.min_time.max(pour_end)
}

impl Observer for KineticStop {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        let region = self.region.clone().ok_or_else(|| {
            RunError::Unsupported("stop.region: \"panel\" needs a `disc` wall".into())
        })?;
        let (e, n) = region_energy(f, &region, &self.density);
        self.last = (e, n);
        self.write(f.time, n, e)
            .map_err(RunError::output(&self.dir))?;
        // Outputs fall on whole steps: allow round-off in the time.
        let due = f.time >= self.from * (1.0 - 1e-12);
        Ok(if due && n > 0 && e < self.threshold {
            Control::Stop(ENDED_BY.into())
        } else {
            Control::Continue
        })
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        let len = match &mut self.csv {
            Some(w) => Some(crate::output::synced_len(w).map_err(RunError::output(&self.dir))?),
            None => None,
        };
        Ok(Some(checkpoint::to_bytes(&(self.last, len))))
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), RunError> {
        let (last, len): ((f64, usize), Option<u64>) = checkpoint::from_bytes(state)
            .map_err(|e| RunError::Unsupported(format!("the checkpoint's stop state: {e}")))?;
        self.last = last;
        if let Some(len) = len {
            let path = self.dir.join("stop.csv");
            let f = crate::output::reopen_at(&path, len).map_err(RunError::output(&self.dir))?;
            self.csv = Some(std::io::BufWriter::new(f));
        }
        Ok(())
    }

    fn finish(&mut self, s: &mut Summary, _out: &Path) -> Result<(), RunError> {
        if let Some(w) = &mut self.csv {
            let _ = w.flush();
        }
        s.metrics
            .insert("stop_kinetic_energy".into(), json!(self.last.0));
        s.metrics
            .insert("stop_region_particles".into(), json!(self.last.1));
        Ok(())
    }
}
