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
    let piece = Csr::whole(row, from);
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

/// The histories of one kind of pair (particle pairs or wall candidates), by pair.
pub(super) struct Histories<'a> {
    pub touching: &'a [u8],
    pub shear: &'a [Vec3],
    /// Empty unless the rolling model keeps a torque per contact.
    pub roll: &'a [Vec3],
}

/// One piece of the new histories.
type HistoryPiece<'a> = (Slices<'a, u8>, (Slices<'a, Vec3>, Option<Slices<'a, Vec3>>));

fn slices<T>(data: &mut Vec<T>, len: usize, zero: T) -> Slices<'_, T>
where
    T: Clone,
{
    data.clear();
    data.resize(len, zero);
    Slices::whole(data)
}

/// The new pairs' flags and vectors from `old[from[k]]` (vectors negated for a flipped
/// pair; zero without a source), in one pass; `roll` only when given.
pub(super) fn carry(
    from: &[u32],
    old: &Histories,
    touching: &mut Vec<u8>,
    shear: &mut Vec<Vec3>,
    roll: Option<&mut Vec<Vec3>>,
) {
    let n = from.len();
    let roll = roll.map(|r| slices(r, n, Vec3::zeros()));
    let piece: HistoryPiece = (
        slices(touching, n, 0),
        (slices(shear, n, Vec3::zeros()), roll),
    );
    parallel::for_each(piece, &|(t, (s, mut r)): HistoryPiece| {
        let from = &from[t.start..t.start + t.data.len()];
        for (k, &f) in from.iter().enumerate() {
            if f == NONE {
                continue;
            }
            let (q, flipped) = ((f & !FLIPPED) as usize, f & FLIPPED != 0);
            t.data[k] = old.touching[q];
            s.data[k] = flip(old.shear[q], flipped);
            if let Some(r) = r.as_mut() {
                r.data[k] = flip(old.roll[q], flipped);
            }
        }
    });
}

/// `-v` for a flipped pair, else `v`.
#[inline(always)]
fn flip(v: Vec3, flipped: bool) -> Vec3 {
    if flipped {
        -v
    } else {
        v
    }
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
    let piece = Csr::whole(row, from);
    parallel::for_each(piece, &|c: Csr<u32>| {
        let base = c.base();
        for i in c.start..c.end {
            let oi = old_of[i];
            if oi == NONE {
                continue;
            }
            let (s, e) = (
                old.wall_row[oi as usize] as usize,
                old.wall_row[oi as usize + 1] as usize,
            );
            let (a, b) = (row[i] as usize, row[i + 1] as usize);
            for (k, &w) in (a..b).zip(&wall[a..b]) {
                if let Some(q) = (s..e).find(|&q| old.wall[q] == w) {
                    c.data[k - base] = q as u32;
                }
            }
        }
    });
}
