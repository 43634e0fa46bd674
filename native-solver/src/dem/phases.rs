//! Where a DEM step's time goes: wall seconds per phase, summed over the steps of a state
//! (`DemState::phases`), for `bridge bench` to print beside its totals.
//!
//! A phase is timed on the calling thread around the whole of its work, the threads'
//! share included, so on two threads a phase that does not speed up shows as many seconds
//! as on one. Reading the clock costs some tens of nanoseconds; a step reads it five
//! times, and six more when it builds the lists (a step of the benchmark scenes is tens to
//! hundreds of microseconds).

use std::time::Instant;

/// The phases of a step: the drift (half kick and positions), the neighbour lists when
/// rebuilt (and their parts), and the two force passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Half kick, drift and the skin and domain checks.
    Drift,
    /// A neighbour-list build, all of it (the parts below and the rest).
    Lists,
    /// The cell sort and the reordering of the particles.
    ListsSort,
    /// The pair search and its transpose.
    ListsSearch,
    /// The pairs' histories carried from the previous lists.
    ListsHistories,
    /// The wall candidates and their histories.
    ListsWalls,
    /// Force pass 1: each particle's half-list pairs.
    Pairs,
    /// Force pass 2: the pairs as second particle, the walls, the closing half kick.
    Gather,
}

impl Phase {
    pub const ALL: [Phase; 8] = [
        Phase::Drift,
        Phase::Lists,
        Phase::ListsSort,
        Phase::ListsSearch,
        Phase::ListsHistories,
        Phase::ListsWalls,
        Phase::Pairs,
        Phase::Gather,
    ];

    /// The phase's name; a part of a list build is `lists.` and the part.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Drift => "drift",
            Phase::Lists => "lists",
            Phase::ListsSort => "lists.sort",
            Phase::ListsSearch => "lists.search",
            Phase::ListsHistories => "lists.histories",
            Phase::ListsWalls => "lists.walls",
            Phase::Pairs => "pairs",
            Phase::Gather => "gather",
        }
    }
}

/// Wall seconds per [`Phase`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Phases {
    seconds: [f64; Phase::ALL.len()],
}

impl Phases {
    /// Adds the time since `start` to `phase`; returns now, the next phase's start.
    pub fn add(&mut self, phase: Phase, start: Instant) -> Instant {
        let now = Instant::now();
        self.seconds[phase as usize] += (now - start).as_secs_f64();
        now
    }

    pub fn seconds(&self, phase: Phase) -> f64 {
        self.seconds[phase as usize]
    }

    /// The seconds of `self` less those of `earlier`, phase by phase.
    pub fn since(&self, earlier: &Phases) -> Phases {
        let mut d = *self;
        for (a, b) in d.seconds.iter_mut().zip(&earlier.seconds) {
            *a -= b;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adds_to_its_phase_only() {
        let mut p = Phases::default();
        let t0 = Instant::now();
        std::thread::sleep(std::time::Duration::from_millis(2));
        let t1 = p.add(Phase::Pairs, t0);
        assert!(p.seconds(Phase::Pairs) >= 0.002);
        assert_eq!(p.seconds(Phase::Gather), 0.0);
        let before = p;
        p.add(Phase::Gather, t1);
        let d = p.since(&before);
        assert_eq!(d.seconds(Phase::Pairs), 0.0);
        assert!(d.seconds(Phase::Gather) >= 0.0);
    }
}
