//! A particle dropped onto the floor (the built-in `drop`): free fall, one impact, the
//! rebound. References: the impact speed of free fall, sqrt(v0^2 + 2 g (z0 - z_c)) with z_c
//! the height of the centre at first contact (floor + r); the rebound speed e times the impact
//! speed, e the restitution of the particle-wall pair (LIGGGHTS' Hertz and Hooke damping
//! reproduce e exactly); the rebound apex z_c + (e v)^2 / (2 g).
//!
//! Metrics: `impact_velocity` and `impact_velocity_reference`, `restitution` (rebound over
//! impact speed, from the largest downward and the following largest upward speed in the
//! trace) and `restitution_reference`, `rebound_apex` and `rebound_apex_reference`.
//! The trace is sampled at the output interval: the speeds of the outputs just before and
//! just after the bounce are carried to the height of first contact by energy conservation
//! in free flight.

use serde_json::{json, Value};

use super::{Analyser, Context, Snapshot};
use crate::scene::format::{Scene, WallSpec};

pub struct Impact {
    id: u64,
    g: f64,
    z0: f64,
    w0: f64,
    z_contact: f64,
    restitution: f64,
    samples: Vec<(f64, f64, f64)>,
}

impl Impact {
    pub fn new(scene: &Scene, ctx: &Context, id: u64) -> Option<Self> {
        let p = scene.particles.iter().find(|p| p.id == id)?;
        let r = 0.5 * p.diameter;
        // The floor: the domain bottom (domain walls) or the highest upward plane below.
        let mut floor: Option<(f64, &str)> = None;
        for w in &scene.walls {
            match w {
                WallSpec::Domain { material } => {
                    floor = Some((scene.domain.min[2], material.as_str()));
                }
                WallSpec::Plane {
                    point,
                    normal,
                    material,
                } if normal[2] > 0.0
                    && normal[0] == 0.0
                    && normal[1] == 0.0
                    && point[2] < p.position[2]
                    && floor.is_none_or(|f| point[2] > f.0) =>
                {
                    floor = Some((point[2], material.as_str()));
                }
                _ => {}
            }
        }
        let (zf, wall_mat) = floor?;
        let e_p = scene.materials.get(&p.material)?.restitution;
        let e_w = scene.materials.get(wall_mat)?.restitution;
        Some(Self {
            id,
            g: ctx.gravity.norm(),
            z0: p.position[2],
            w0: p.velocity[2],
            z_contact: zf + r,
            restitution: 0.5 * (e_p + e_w),
            samples: Vec::new(),
        })
    }
}

impl Analyser for Impact {
    fn observe(&mut self, s: &Snapshot) {
        if let Some(k) = s.ids.iter().position(|&i| i == self.id) {
            self.samples.push((s.time, s.pos[k].z, s.vel[k].z));
        }
    }

    fn save(&self) -> Vec<u8> {
        crate::output::state::to_bytes(&self.samples)
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), crate::output::state::DecodeError> {
        self.samples = crate::output::state::from_bytes(state)?;
        Ok(())
    }

    fn metrics(&self) -> Vec<(String, Value)> {
        let v_ref = (self.w0 * self.w0 + 2.0 * self.g * (self.z0 - self.z_contact)).sqrt();
        let e = self.restitution;
        let mut m = vec![
            ("impact_velocity_reference".to_string(), json!(v_ref)),
            ("restitution_reference".to_string(), json!(e)),
            (
                "rebound_apex_reference".to_string(),
                json!(self.z_contact + (e * v_ref).powi(2) / (2.0 * self.g)),
            ),
        ];
        // The first bounce: the first sample moving up after moving down.
        let Some(up) = (1..self.samples.len())
            .find(|&k| self.samples[k].2 > 0.0 && self.samples[k - 1].2 < 0.0)
        else {
            return m;
        };
        let (_, z_dn, w_dn) = self.samples[up - 1];
        let (_, z_up, w_up) = self.samples[up];
        // Carry the sampled speeds to the height of first contact (free flight, energy).
        let at_contact =
            |w: f64, z: f64| (w * w + 2.0 * self.g * (z - self.z_contact).max(0.0)).sqrt();
        let impact = at_contact(w_dn, z_dn);
        let rebound = at_contact(w_up, z_up);
        let apex = self.samples[up..]
            .iter()
            .take_while(|s| s.2 >= 0.0)
            .map(|s| s.1)
            .fold(f64::NEG_INFINITY, f64::max);
        m.push(("impact_velocity".into(), json!(impact)));
        m.push(("restitution".into(), json!(rebound / impact)));
        if apex.is_finite() {
            m.push(("rebound_apex".into(), json!(apex)));
        }
        m
    }
}
