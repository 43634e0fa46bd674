//! Carrying contact histories from the previous lists into the new ones.
//!
//! Every new pair (a, b) looks up the pair of the same two particles in the previous lists
//! (indices at the previous build: `old_of`, [`NONE`] for a particle inserted since). A pair
//! stored the other way round, (b, a), gives its history with the sign changed (the
//! displacement and the rolling torque are those of the first particle). A pair not in the
//! previous lists was not touching: it starts from no history. Wall candidates alike, by
//! particle and wall.

use super::{Lists, NONE};
use crate::dem::parallel::{self, Csr, Slices};
use crate::math::Vec3;

/// Marks a source pair stored the other way round.
const FLIPPED: u32 = 1 << 31;

/// For every new pair, its pair in `old` (`| FLIPPED` when stored the other way round), or
/// [`NONE`].
pub(super) fn sources(
    old: &Lists,
    old_of: &[u32],
    row: &[u32],
    partner: &[u32],
    from: &mut Vec<u32>,
) {
    let n = row.len() - 1;
    from.clear();
    from.resize(partner.len(), NONE);
    if old.row.is_empty() {
        return;
    }
    let find = |i: u32, j: u32| -> Option<u32> {
        let (s, e) = (
            old.row[i as usize] as usize,
            old.row[i as usize + 1] as usize,
        );
        let at = old.partner[s..e].binary_search(&j).ok()?;
        Some((s + at) as u32)
    };
    let piece = Csr {
        start: 0,
        end: n,
        row,
        data: from.as_mut_slice(),
    };
    parallel::for_each(piece, &|c: Csr<u32>| {
        let base = c.base();
        for a in c.start..c.end {
            let oa = old_of[a];
            for k in row[a] as usize..row[a + 1] as usize {
                let ob = old_of[partner[k] as usize];
                c.data[k - base] = if oa == NONE || ob == NONE {
                    NONE
                } else if oa < ob {
                    find(oa, ob).unwrap_or(NONE)
                } else {
                    find(ob, oa).map_or(NONE, |k| k | FLIPPED)
                };
            }
        }
    });
}

/// `new[k]` from `old[from[k]]`, negated for a flipped pair; zero without a source.
pub(super) fn vectors(from: &[u32], old: &[Vec3], new: &mut Vec<Vec3>) {
    new.clear();
    new.resize(from.len(), Vec3::zeros());
    let piece = Slices {
        start: 0,
        data: new.as_mut_slice(),
    };
    parallel::for_each(piece, &|c: Slices<Vec3>| {
        for (v, &f) in c.data.iter_mut().zip(&from[c.start..]) {
            if f != NONE {
                let h = old[(f & !FLIPPED) as usize];
                *v = if f & FLIPPED != 0 { -h } else { h };
            }
        }
    });
}

/// `new[k]` from `old[from[k]]`; zero without a source.
pub(super) fn flags(from: &[u32], old: &[u8], new: &mut Vec<u8>) {
    new.clear();
    new.extend(from.iter().map(|&f| {
        if f == NONE {
            0
        } else {
            old[(f & !FLIPPED) as usize]
        }
    }));
}

/// For every new wall candidate, the same particle and wall in `old`, or [`NONE`].
pub(super) fn wall_sources(
    old: &Lists,
    old_of: &[u32],
    row: &[u32],
    wall: &[u16],
    from: &mut Vec<u32>,
) {
    from.clear();
    from.resize(wall.len(), NONE);
    if old.wall_row.is_empty() {
        return;
    }
    for i in 0..row.len() - 1 {
        let oi = old_of[i];
        if oi == NONE {
            continue;
        }
        let (s, e) = (
            old.wall_row[oi as usize] as usize,
            old.wall_row[oi as usize + 1] as usize,
        );
        for k in row[i] as usize..row[i + 1] as usize {
            if let Some(q) = (s..e).find(|&q| old.wall[q] == wall[k]) {
                from[k] = q as u32;
            }
        }
    }
}
