//! `/scene/particles`: the particles as spheres in Foxglove's well-known
//! `foxglove.SceneUpdate` message, so its 3D panel shows a recording without set-up.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::messages::Xyz;
use crate::output::frame::ParticlesView;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Time {
    pub sec: u64,
    pub nsec: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Pose {
    pub position: Xyz,
    pub orientation: Quaternion,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Sphere {
    pub pose: Pose,
    pub size: Xyz,
    pub color: Color,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Entity {
    pub timestamp: Time,
    pub frame_id: String,
    pub id: String,
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: Vec<Value>,
    pub arrows: Vec<Value>,
    pub cubes: Vec<Value>,
    pub spheres: Vec<Sphere>,
    pub cylinders: Vec<Value>,
    pub lines: Vec<Value>,
    pub triangles: Vec<Value>,
    pub texts: Vec<Value>,
    pub models: Vec<Value>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SceneUpdate {
    pub deletions: Vec<Value>,
    pub entities: Vec<Entity>,
}

/// Colours by material index.
const PALETTE: [[f64; 3]; 4] = [
    [0.85, 0.65, 0.3],
    [0.3, 0.5, 0.85],
    [0.4, 0.75, 0.4],
    [0.8, 0.3, 0.3],
];

/// The particles at log time `ns` as one entity of spheres.
pub fn scene_update(p: &ParticlesView, ns: u64) -> SceneUpdate {
    let spheres = (0..p.len())
        .map(|k| {
            let c = PALETTE[p.material[k] as usize % PALETTE.len()];
            let d = 2.0 * p.radius[k];
            Sphere {
                pose: Pose {
                    position: p.pos[k].into(),
                    orientation: Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    },
                },
                size: Xyz { x: d, y: d, z: d },
                color: Color {
                    r: c[0],
                    g: c[1],
                    b: c[2],
                    a: 1.0,
                },
            }
        })
        .collect();
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![Entity {
            timestamp: Time {
                sec: ns / 1_000_000_000,
                nsec: ns % 1_000_000_000,
            },
            frame_id: "world".into(),
            id: "particles".into(),
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres,
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }],
    }
}
