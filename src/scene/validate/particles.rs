//! Checks of the initial particles (ids, sizes, inside the domain, no overlaps), the loads
//! on them and the traced ids.

use std::collections::{HashMap, HashSet};

use super::super::format::{Trace, V3};
use super::Checker;

/// The particles' own fields; returns their ids.
pub(super) fn check(c: &mut Checker) -> HashSet<u64> {
    let scene = c.scene;
    let mut ids = HashSet::new();
    for (k, p) in scene.particles.iter().enumerate() {
        let f = |s: &str| format!("particles[{k}].{s}");
        if !ids.insert(p.id) {
            c.err(f("id"), format!("id {} is used twice", p.id));
        }
        c.positive(&f("diameter"), p.diameter);
        c.material(&f("material"), &p.material);
        if !c.inside_domain(&p.position) {
            c.err(
                f("position"),
                format!(
                    "particle {} at {:?} is outside the domain {:?}..{:?}",
                    p.id, p.position, scene.domain.min, scene.domain.max
                ),
            );
        }
    }

    check_overlaps(c);
    ids
}

/// Loads name an initial particle; traced ids an initial or a poured one.
pub(super) fn loads_and_trace(c: &mut Checker, ids: &HashSet<u64>) {
    let scene = c.scene;
    for (k, l) in scene.loads.iter().enumerate() {
        if !ids.contains(&l.particle) {
            c.err(
                format!("loads[{k}].particle"),
                format!("no particle has id {}", l.particle),
            );
        }
        c.non_negative(&format!("loads[{k}].from"), l.from);
    }
    if let Some(Trace::Ids(list)) = &scene.trace {
        // A pour numbers its particles from the largest initial id + 1 on.
        let first = scene.particles.iter().map(|p| p.id + 1).max().unwrap_or(0);
        let poured = first..first + scene.pour.as_ref().map_or(0, |p| p.count as u64);
        for (k, id) in list.iter().enumerate() {
            if !ids.contains(id) && !poured.contains(id) {
                c.err(
                    format!("trace[{k}]"),
                    format!(
                        "no particle has id {id} (initial particles, or ids {}..{} from the pour)",
                        poured.start, poured.end
                    ),
                );
            }
        }
    }
}

/// Initial particles may touch but not overlap (a cell hash keeps this O(N)).
fn check_overlaps(c: &mut Checker) {
    let ps = &c.scene.particles;
    let dmax = ps.iter().map(|p| p.diameter).fold(0.0, f64::max);
    if dmax <= 0.0 {
        return;
    }
    let key = |x: &V3| [0, 1, 2].map(|k| (x[k] / dmax).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (k, p) in ps.iter().enumerate() {
        grid.entry(key(&p.position)).or_default().push(k);
    }
    let mut found = Vec::new();
    for (a, p) in ps.iter().enumerate() {
        let [x, y, z] = key(&p.position);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &b in grid.get(&[x + dx, y + dy, z + dz]).into_iter().flatten() {
                        if b <= a {
                            continue;
                        }
                        let q = &ps[b];
                        let d2: f64 = (0..3)
                            .map(|k| (p.position[k] - q.position[k]).powi(2))
                            .sum();
                        let rs = 0.5 * (p.diameter + q.diameter);
                        // Touching within round-off is allowed.
                        if d2.sqrt() < rs * (1.0 - 1e-9) {
                            found.push((a, b, rs - d2.sqrt()));
                        }
                    }
                }
            }
        }
    }
    found.sort_by_key(|f| (f.0, f.1));
    for (a, b, ov) in found.into_iter().take(10) {
        c.err(
            format!("particles[{b}].position"),
            format!(
                "particle {} overlaps particle {} by {:.3e} m; initial particles must not overlap",
                ps[b].id, ps[a].id, ov
            ),
        );
    }
}
