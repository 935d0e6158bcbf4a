//! The bond engine's lasting state, for a saved simulation state: the
//! store with every bond's history and the rupture log, the bonds formed
//! so far and the slow laws' clocks (the force pass's buffers are left
//! out).

use serde::{Deserialize, Serialize};

use super::*;

/// The lasting state of a [`BondEngine`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SavedBonds {
    store: BondStore,
    broken: Vec<(usize, RuptureEvent)>,
    formed: usize,
    slow: SlowClocks,
}

impl BondEngine {
    /// A copy of the lasting state.
    pub(crate) fn saved(&self) -> SavedBonds {
        SavedBonds {
            store: self.store.clone(),
            broken: self.broken.clone(),
            formed: self.formed,
            slow: self.slow,
        }
    }

    /// Takes the lasting state `saved` if it fits the laws (the same
    /// history and creep state per bond) and `grains` grains; says what
    /// does not fit.
    pub(crate) fn restore(&mut self, saved: SavedBonds, grains: usize) -> Result<(), String> {
        let (store, own) = (&saved.store, &self.store);
        if (store.width(), store.creep_width()) != (own.width(), own.creep_width()) {
            return Err(format!(
                "bonds of {} history and {} creep values where the laws keep {} and {}",
                store.width(),
                store.creep_width(),
                own.width(),
                own.creep_width()
            ));
        }
        store.check_consistent(grains)?;
        if saved.broken.iter().any(|&(b, _)| b >= store.len()) {
            return Err("a broken bond outside the store".into());
        }
        self.store = saved.store;
        self.broken = saved.broken;
        self.formed = saved.formed;
        self.slow = saved.slow;
        Ok(())
    }
}
