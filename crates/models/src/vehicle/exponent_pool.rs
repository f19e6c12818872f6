//! Maximal exponents of continuation points, computed several at a time in SIMD lanes.
//!
//! A continuation advances its points one after the other and leaves each point's
//! classification, the maximal exponent included, to whichever thread is free. Each point
//! registers its exponent here when it is advanced; the first classification that asks for
//! its exponent computes it together with up to a lane width of other registered ones that
//! can share lanes. Every lane gives the bits its point gives alone
//! ([`max_exponents`]), so which points happen to be grouped (it depends on the threads'
//! timing) never shows in the results.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Condvar, Mutex, MutexGuard};

use ridechaos_core::analysis::classify::ExponentRequest;
use ridechaos_core::analysis::lyapunov::LyapunovExponents;
use ridechaos_core::IntegrationError;

use super::ensemble::{max_exponents, share_lanes, LaneWidth};
use super::model::{Vehicle, STATE_LEN};

type Exponent = Result<LyapunovExponents, IntegrationError>;

/// Registered exponents, by registration number.
#[derive(Default)]
pub(super) struct ExponentPool {
    state: Mutex<PoolState>,
    /// Signalled whenever computed exponents are stored.
    computed: Condvar,
}

#[derive(Default)]
struct PoolState {
    next: u64,
    entries: BTreeMap<u64, Entry>,
    /// Entries being computed whose ticket was dropped: discarded when they are done.
    abandoned: BTreeSet<u64>,
}

enum Entry {
    Waiting(Box<(Vehicle, ExponentRequest<STATE_LEN>)>),
    Computing,
    Done(Exponent),
    /// The thread computing it panicked.
    Lost,
}

/// A point's claim on its registered exponent; dropping it unclaimed withdraws the entry.
pub(super) struct Ticket<'a> {
    pool: &'a ExponentPool,
    id: u64,
}

impl ExponentPool {
    fn lock(&self) -> MutexGuard<'_, PoolState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Register the exponent `request` of `vehicle`.
    pub fn register(&self, vehicle: Vehicle, request: ExponentRequest<STATE_LEN>) -> Ticket<'_> {
        let mut state = self.lock();
        let id = state.next;
        state.next += 1;
        state
            .entries
            .insert(id, Entry::Waiting(Box::new((vehicle, request))));
        Ticket { pool: self, id }
    }

    /// The exponent of `id`: computed by another thread, or now, together with other
    /// waiting entries that share its lanes.
    fn take(&self, id: u64) -> Exponent {
        let mut state = self.lock();
        loop {
            match state.entries.get(&id) {
                Some(Entry::Done(_)) => match state.entries.remove(&id) {
                    Some(Entry::Done(exponent)) => return exponent,
                    _ => unreachable!("the entry was done"),
                },
                Some(Entry::Computing) => {
                    state = self.computed.wait(state).unwrap_or_else(|e| e.into_inner());
                }
                Some(Entry::Waiting(_)) => {
                    let group = claim_group(&mut state, id);
                    drop(state);
                    self.compute(group);
                    state = self.lock();
                }
                Some(Entry::Lost) => panic!("the thread computing this point's exponent panicked"),
                None => unreachable!("a ticket's entry stays until it is taken"),
            }
        }
    }

    /// Compute a claimed group and store the results.
    fn compute(&self, group: Vec<(u64, Box<(Vehicle, ExponentRequest<STATE_LEN>)>)>) {
        let ids: Vec<u64> = group.iter().map(|(id, _)| *id).collect();
        // Should the computation panic, the waiting threads learn it instead of waiting.
        let mut guard = LostOnUnwind {
            pool: self,
            ids: &ids,
            armed: true,
        };
        let vehicles: Vec<&Vehicle> = group.iter().map(|(_, e)| &e.0).collect();
        let starts: Vec<_> = group.iter().map(|(_, e)| e.1.start).collect();
        let request = &group[0].1 .1;
        let results = max_exponents(
            &vehicles,
            request.t1,
            &starts,
            &request.settings,
            LaneWidth::for_exponents(),
        );
        guard.armed = false;
        let mut state = self.lock();
        for (id, exponent) in ids.iter().zip(results) {
            if state.abandoned.remove(id) {
                state.entries.remove(id);
            } else {
                state.entries.insert(*id, Entry::Done(exponent));
            }
        }
        drop(state);
        self.computed.notify_all();
    }

    /// Withdraw `id` (its point no longer needs it).
    fn forget(&self, id: u64) {
        let mut state = self.lock();
        if matches!(state.entries.get(&id), Some(Entry::Computing)) {
            state.abandoned.insert(id);
        } else {
            state.entries.remove(&id);
        }
    }
}

/// Mark `id` and the waiting entries that can share lanes with it (oldest first, up to the
/// lane width) as being computed, and take their requests.
fn claim_group(
    state: &mut PoolState,
    id: u64,
) -> Vec<(u64, Box<(Vehicle, ExponentRequest<STATE_LEN>)>)> {
    let lanes = LaneWidth::for_exponents().lanes();
    let Some(Entry::Waiting(first)) = state.entries.insert(id, Entry::Computing) else {
        unreachable!("the entry was waiting");
    };
    let shares = |other: &(Vehicle, ExponentRequest<STATE_LEN>)| {
        let (ra, rb) = (&first.1, &other.1);
        ra.t1.to_bits() == rb.t1.to_bits()
            && ra.settings == rb.settings
            && share_lanes(&first.0, &other.0)
    };
    let mates: Vec<u64> = state
        .entries
        .iter()
        .filter(|(_, e)| matches!(e, Entry::Waiting(w) if shares(w)))
        .map(|(other, _)| *other)
        .take(lanes - 1)
        .collect();
    let mut group = vec![(id, first)];
    for other in mates {
        if let Some(Entry::Waiting(w)) = state.entries.insert(other, Entry::Computing) {
            group.push((other, w));
        }
    }
    group
}

/// Marks a group's entries lost when their computation unwinds.
struct LostOnUnwind<'a> {
    pool: &'a ExponentPool,
    ids: &'a [u64],
    armed: bool,
}

impl Drop for LostOnUnwind<'_> {
    fn drop(&mut self) {
        if self.armed {
            let mut state = self.pool.lock();
            for id in self.ids {
                state.entries.insert(*id, Entry::Lost);
            }
            drop(state);
            self.pool.computed.notify_all();
        }
    }
}

impl Ticket<'_> {
    /// The point's exponent (computed now, or by another point's classification).
    pub fn take(self) -> Exponent {
        let (pool, id) = (self.pool, self.id);
        std::mem::forget(self);
        pool.take(id)
    }
}

impl Drop for Ticket<'_> {
    fn drop(&mut self) {
        self.pool.forget(self.id);
    }
}
