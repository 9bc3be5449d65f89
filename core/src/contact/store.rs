//! Per-contact history in fixed memory: one pool of N · K entries in owner order.
//!
//! A contact between spheres i < j lives in i's pool entries; contacts with walls and the
//! rover live in the sphere's entries. An entry lives from first touch to separation.

pub use super::law::ContactHistory;
use crate::error::{Capacity, CapacityError, SweepError};
use crate::math::Real;

/// Who is on the other side of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Partner {
    /// Another sphere (index).
    Sphere(u32),
    /// A wall of the box (0 floor, 1 left, 2 right).
    Wall(u8),
    /// The rover (the smooth rounded square).
    Rover,
    /// Sphere k of a clumped rover ([`crate::rover::RoverShape::Clump`]), k below
    /// [`MAX_ROVER_SPHERES`]: each of its spheres is a partner of its own, with its own
    /// history.
    RoverSphere(u16),
}

const EMPTY: u32 = 0;
const ROVER: u32 = u32::MAX - 8;
const WALL0: u32 = u32::MAX - 4;
/// Most spheres a clumped rover may have: their codes are the [`MAX_ROVER_SPHERES`] codes
/// just below the smooth rover's.
pub const MAX_ROVER_SPHERES: usize = 1024;
/// Code of a clumped rover's sphere 0 (the lowest special code).
const CLUMP0: u32 = ROVER - MAX_ROVER_SPHERES as u32;

impl Partner {
    /// Compact code stored in a slot (0 means empty).
    #[inline]
    pub const fn code(self) -> u32 {
        match self {
            Partner::Sphere(j) => j + 1,
            Partner::Wall(w) => WALL0 + w as u32,
            Partner::Rover => ROVER,
            // A clump index beyond the range saturates at the last clump code (callers
            // keep k < MAX_ROVER_SPHERES; the rover's layout refuses more spheres).
            Partner::RoverSphere(k) => {
                let k = k as u32;
                if k < MAX_ROVER_SPHERES as u32 {
                    CLUMP0 + k
                } else {
                    ROVER - 1
                }
            }
        }
    }
    /// Decode a slot's code.
    #[inline]
    pub const fn from_code(c: u32) -> Option<Self> {
        if c == EMPTY {
            None
        } else if c == ROVER {
            Some(Partner::Rover)
        } else if c >= CLUMP0 && c < ROVER {
            Some(Partner::RoverSphere((c - CLUMP0) as u16))
        } else if c > ROVER && c < WALL0 {
            None
        } else if c >= WALL0 {
            Some(Partner::Wall((c - WALL0) as u8))
        } else {
            Some(Partner::Sphere(c - 1))
        }
    }
}

/// One contact entry of the pool, as read from the store (the store keeps partners and histories in
/// arrays of their own, so that a 16-bit partner code costs no padding).
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct ContactEntry<R: Real> {
    /// Partner code ([`Partner::code`]; 0 = empty slot).
    pub partner: u32,
    /// History of the contact.
    pub history: ContactHistory<R>,
}

/// True for the code of the rover or of one of a clumped rover's spheres.
#[inline]
pub const fn is_rover_code(code: u32) -> bool {
    code >= CLUMP0 && code <= ROVER
}

/// A partner code as stored: 16 bits. Sphere codes (index + 1) are below
/// [`MAX_SPHERES`] + 1; the wall, rover and clumped-rover codes at the top of the 32-bit
/// range map to the top of the 16-bit range.
type StoredCode = u16;

/// Most spheres a store can name (sphere codes must stay below the wall and rover codes).
pub const MAX_SPHERES: usize = (StoredCode::MAX as u32 - (u32::MAX - CLUMP0)) as usize - 1;

/// Distance between a special (wall, rover) code and its stored form.
const SPECIAL_SHIFT: u32 = u32::MAX - StoredCode::MAX as u32;

/// The stored form of a partner code (None: a sphere index beyond [`MAX_SPHERES`]).
#[inline]
const fn pack(code: u32) -> Option<StoredCode> {
    if code >= CLUMP0 {
        Some((code - SPECIAL_SHIFT) as StoredCode)
    } else if code <= MAX_SPHERES as u32 {
        Some(code as StoredCode)
    } else {
        None
    }
}

/// The partner code of a stored one.
#[inline]
const fn unpack(stored: StoredCode) -> u32 {
    let c = stored as u32;
    if c >= CLUMP0 - SPECIAL_SHIFT {
        c + SPECIAL_SHIFT
    } else {
        c
    }
}

/// Bytes of one contact slot in a store of precision `R`: a 16-bit partner code and its
/// history.
pub const fn entry_bytes<R: Real>() -> usize {
    core::mem::size_of::<StoredCode>() + core::mem::size_of::<ContactHistory<R>>()
}

/// Most contacts one sphere may own at a time: the sweep copies an owner's entries to a
/// buffer of this size while it visits it. More is [`Capacity::ContactsPerParticle`].
pub const MAX_PER_OWNER: usize = 16;

/// Contact histories of N spheres in one pool of N · K entries (K entries per sphere on
/// average), in owner order.
///
/// A sphere's contacts are a run of entries, `start[i]` up to the next owner's start (the
/// last owner's up to `end`); a removed contact leaves a hole (code 0) until the next
/// sweep. Each force evaluation is one *sweep* over the owners in index order: it moves
/// the packed entries to the top of the pool, then for each owner copies its old entries
/// to a small buffer and appends, from the bottom, the contacts it touches this step (with
/// the old history, or a zeroed one for a new contact). Contacts not touched are not
/// copied, so they end. The bottom (written) part never overtakes the top (unread) part
/// unless the pool is full, which is [`Capacity::Contacts`]. The order of a sphere's
/// entries is the order its contacts were visited; no force depends on it.
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct ContactStore<R: Real, const N: usize, const K: usize> {
    /// Stored partner codes (0 = hole), the pool as N rows of K.
    partners: [[StoredCode; K]; N],
    /// Histories of the entries of `partners`.
    history: [[ContactHistory<R>; K]; N],
    /// First entry of each owner (owners `0..owners`).
    start: [u32; N],
    /// Spheres `0..owners` have runs of entries; the others own none.
    owners: u32,
    /// Entries in use: `0..end` (live ones and holes).
    end: u32,
    /// The sweep in progress, if any.
    sweep: SweepState,
    /// The visited owner's old entries.
    old_codes: [StoredCode; MAX_PER_OWNER],
    old_history: [ContactHistory<R>; MAX_PER_OWNER],
    /// Most entries one sphere has held since the last [`Self::reset_peak`].
    peak: u32,
    /// Most pool entries in use at once (written this sweep + not yet read) since the last
    /// [`Self::reset_peak`]: a pool of at least this many entries holds every contact.
    pool_peak: u32,
}

/// The entries of consecutive owners written outside a sweep ([`ContactStore::rewrite`]).
pub(crate) struct HeldRun<'a, R: Real> {
    /// The owners.
    pub owners: core::ops::Range<usize>,
    /// Each owner's first entry, counted from the run's first.
    pub starts: &'a [u32],
    /// Partner codes ([`Partner::code`]) of the entries, in order.
    pub codes: &'a [u32],
    /// Their histories.
    pub histories: &'a [ContactHistory<R>],
}

/// State of a sweep (all zero: none).
#[derive(Debug, Clone, Copy, Default, bytemuck::Zeroable)]
struct SweepState {
    active: bool,
    /// The old entries were moved up by this many places.
    shift: u32,
    /// Owners and end before the sweep.
    old_owners: u32,
    old_end: u32,
    /// Next owner the sweep may visit.
    next_owner: u32,
    /// Entries of the visited owner in `old_codes`.
    old_len: u32,
    /// First unread old entry (the visited owner's are read): the written part must stay
    /// below it.
    limit: u32,
    /// Next entry to write.
    write: u32,
}

impl<R: Real, const N: usize, const K: usize> ContactStore<R, N, K> {
    const EMPTY_HISTORY: ContactHistory<R> = ContactHistory::NEW;
    const _K_IS_POSITIVE: () = assert!(K >= 1, "K must be at least 1");
    const _N_FITS_A_CODE: () = assert!(N <= MAX_SPHERES, "N must be at most MAX_SPHERES");
    const _POOL_FITS_U32: () = assert!(N * K < u32::MAX as usize, "N · K must fit in u32");
    /// Entries of the pool.
    pub const CAPACITY: usize = N * K;

    /// An empty store.
    pub const fn new() -> Self {
        let () = Self::_K_IS_POSITIVE;
        let () = Self::_N_FITS_A_CODE;
        let () = Self::_POOL_FITS_U32;
        ContactStore {
            partners: [[EMPTY as StoredCode; K]; N],
            history: [[Self::EMPTY_HISTORY; K]; N],
            start: [0; N],
            owners: 0,
            end: 0,
            sweep: SweepState {
                active: false,
                shift: 0,
                old_owners: 0,
                old_end: 0,
                next_owner: 0,
                old_len: 0,
                limit: 0,
                write: 0,
            },
            old_codes: [EMPTY as StoredCode; MAX_PER_OWNER],
            old_history: [Self::EMPTY_HISTORY; MAX_PER_OWNER],
            peak: 0,
            pool_peak: 0,
        }
    }

    fn pool_full() -> CapacityError {
        CapacityError {
            what: Capacity::Contacts,
            limit: Self::CAPACITY as u32,
        }
    }

    fn owner_full() -> CapacityError {
        CapacityError {
            what: Capacity::ContactsPerParticle,
            limit: MAX_PER_OWNER as u32,
        }
    }

    fn beyond() -> CapacityError {
        CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        }
    }

    /// Empty the store (no contacts, no peaks).
    pub fn clear(&mut self) {
        self.owners = 0;
        self.end = 0;
        self.sweep = SweepState::default();
        self.peak = 0;
        self.pool_peak = 0;
    }

    /// The range of `owner`'s entries (empty for a sphere that owns none).
    fn range(&self, owner: usize) -> core::ops::Range<usize> {
        if owner >= self.owners as usize {
            return 0..0;
        }
        let s = self.start.get(owner).copied().unwrap_or(0) as usize;
        let e = if owner + 1 < self.owners as usize {
            self.start.get(owner + 1).copied().unwrap_or(0) as usize
        } else {
            self.end as usize
        };
        s..e.max(s)
    }

    fn codes(&self) -> &[StoredCode] {
        self.partners.as_flattened()
    }

    fn histories(&self) -> &[ContactHistory<R>] {
        self.history.as_flattened()
    }

    /// Live contacts of sphere `owner`, in the order they were visited (none if out of
    /// range).
    pub fn entries(&self, owner: usize) -> impl Iterator<Item = ContactEntry<R>> + '_ {
        let r = self.range(owner);
        let codes = self.codes().get(r.clone()).unwrap_or(&[]);
        let hist = self.histories().get(r).unwrap_or(&[]);
        codes
            .iter()
            .zip(hist)
            .filter(|(c, _)| **c != EMPTY as StoredCode)
            .map(|(c, h)| ContactEntry {
                partner: unpack(*c),
                history: *h,
            })
    }

    /// True when `owner` holds at least one live contact.
    pub fn has_contacts(&self, owner: usize) -> bool {
        self.entries(owner).next().is_some()
    }

    /// Start a sweep over the owners (a force evaluation): moves the entries in use to the
    /// top of the pool and returns the guard through which owners are visited
    /// ([`Sweep::visit`], in increasing order) and their contacts entered
    /// ([`Visit::find_or_insert`]); [`Sweep::finish`] closes it (so does dropping the
    /// guard, as [`Sweep::finish`] of the owners visited).
    ///
    /// ```
    /// use hop_core::contact::{Partner, store::ContactStore};
    /// let mut s = ContactStore::<f64, 2, 2>::new();
    /// let mut sweep = s.sweep();
    /// for owner in 0..2 {
    ///     let mut visit = sweep.visit(owner)?;
    ///     let (_, history) = visit.find_or_insert(Partner::Wall(0))?;
    ///     history.tangential.spring += 1.0;
    /// }
    /// sweep.finish(2);
    /// assert_eq!(s.live(), 2);
    /// # Ok::<(), hop_core::SweepError>(())
    /// ```
    pub fn sweep(&mut self) -> Sweep<'_, R, N, K> {
        self.begin_sweep();
        Sweep { store: self }
    }

    /// Close a sweep left open by a guard that was forgotten ([`core::mem::forget`]) rather
    /// than finished or dropped, as dropping it would have.
    fn settle(&mut self) {
        if self.sweep.active {
            self.end_sweep(self.sweep.next_owner as usize);
        }
    }

    /// Move the entries in use to the top of the pool and open the sweep.
    fn begin_sweep(&mut self) {
        self.settle();
        let cap = Self::CAPACITY;
        let end = (self.end as usize).min(cap);
        let shift = cap - end;
        if shift > 0 && end > 0 {
            self.partners.as_flattened_mut().copy_within(0..end, shift);
            self.history.as_flattened_mut().copy_within(0..end, shift);
        }
        self.sweep = SweepState {
            active: true,
            shift: shift as u32,
            old_owners: self.owners,
            old_end: end as u32,
            next_owner: 0,
            old_len: 0,
            limit: shift as u32,
            write: 0,
        };
    }

    /// Start a sweep whose owners are entered in parts at once ([`SweepPart`]): as
    /// [`Self::sweep`], if the `total` entries the sweep will write stay below the moved
    /// entries (then no part's writes can reach an entry another part still reads);
    /// otherwise nothing happens and `None` says to sweep serially.
    pub(crate) fn parallel_sweep(&mut self, total: usize) -> Option<ParallelSweep<'_, R, N, K>> {
        self.settle();
        let cap = Self::CAPACITY;
        let end = (self.end as usize).min(cap);
        if total > cap - end {
            return None;
        }
        self.begin_sweep();
        let sw = self.sweep;
        self.sweep.active = false;
        Some(ParallelSweep {
            store: self,
            shift: sw.shift,
            old_owners: sw.old_owners,
            old_end: sw.old_end,
            open: true,
        })
    }
    /// Give the owners `from..to` no entries in the sweep (spheres it does not visit).
    fn skip_owners(&mut self, from: usize, to: usize) {
        let w = self.sweep.write;
        for s in self.start.iter_mut().take(to).skip(from) {
            *s = w;
        }
    }

    /// [`Sweep::visit`] on the open sweep.
    #[cfg_attr(not(target_arch = "arm"), inline(never))]
    fn visit(&mut self, owner: usize) -> Result<(), SweepError> {
        let next = self.sweep.next_owner as usize;
        if owner < next {
            return Err(SweepError::OwnerOrder {
                owner: owner as u32,
                next: next as u32,
            });
        }
        if owner >= N {
            return Err(Self::beyond().into());
        }
        let write = self.sweep.write;
        if owner > next {
            self.skip_owners(next, owner);
        }
        // The owner's old run, in the moved pool.
        let (old_owners, shift, limit) = (
            self.sweep.old_owners as usize,
            self.sweep.shift,
            self.sweep.limit,
        );
        let (s, e) = if owner < old_owners {
            let s = self.start.get(owner).copied().unwrap_or(0);
            let e = if owner + 1 < old_owners {
                self.start.get(owner + 1).copied().unwrap_or(0)
            } else {
                self.sweep.old_end
            };
            (s + shift, e.max(s) + shift)
        } else {
            (limit, limit)
        };
        let mut n = 0;
        if e > s {
            let (s, e) = (s as usize, e as usize);
            let codes = self.partners.as_flattened();
            let hist = self.history.as_flattened();
            for (c, h) in codes
                .get(s..e)
                .unwrap_or(&[])
                .iter()
                .zip(hist.get(s..e).unwrap_or(&[]))
                .filter(|(c, _)| **c != EMPTY as StoredCode)
            {
                let (Some(oc), Some(oh)) = (self.old_codes.get_mut(n), self.old_history.get_mut(n))
                else {
                    return Err(Self::owner_full().into());
                };
                *oc = *c;
                *oh = *h;
                n += 1;
            }
        }
        if let Some(st) = self.start.get_mut(owner) {
            *st = write;
        }
        self.sweep.next_owner = owner as u32 + 1;
        self.sweep.old_len = n as u32;
        self.sweep.limit = e.max(limit);
        Ok(())
    }

    /// Close the sweep: spheres `0..owners` have runs (those not visited, none).
    fn end_sweep(&mut self, owners: usize) {
        let owners = owners.min(N);
        let from = self.sweep.next_owner as usize;
        if owners > from {
            self.skip_owners(from, owners);
        }
        self.owners = owners as u32;
        self.end = self.sweep.write;
        self.sweep = SweepState::default();
    }

    /// [`Visit::find_or_insert_entry`] for the visited `owner`: its place among the
    /// owner's contacts this step and its pool entry.
    #[cfg_attr(target_arch = "arm", inline)]
    #[cfg_attr(not(target_arch = "arm"), inline(never))]
    fn enter(&mut self, owner: usize, partner: Partner) -> Result<(usize, usize), CapacityError> {
        let code = pack(partner.code()).ok_or(Self::beyond())?;
        let sw = self.sweep;
        let own = self.start.get(owner).copied().unwrap_or(0);
        let place = sw.write.saturating_sub(own) as usize;
        if place >= MAX_PER_OWNER {
            return Err(Self::owner_full());
        }
        if sw.write >= sw.limit {
            return Err(Self::pool_full());
        }
        let old = self
            .old_codes
            .iter()
            .take(sw.old_len as usize)
            .position(|c| *c == code)
            .and_then(|k| self.old_history.get(k).copied())
            .unwrap_or(Self::EMPTY_HISTORY);
        let w = sw.write as usize;
        let (Some(c), Some(h)) = (
            self.partners.as_flattened_mut().get_mut(w),
            self.history.as_flattened_mut().get_mut(w),
        ) else {
            return Err(Self::pool_full());
        };
        *c = code;
        *h = old;
        let in_use = sw.write + 1 + (Self::CAPACITY as u32).saturating_sub(sw.limit);
        self.pool_peak = self.pool_peak.max(in_use);
        self.peak = self.peak.max(place as u32 + 1);
        self.sweep.write += 1;
        Ok((place, w))
    }

    /// Entries written so far in the current sweep (after it, the entries in use).
    fn entries_written(&self) -> usize {
        if self.sweep.active {
            self.sweep.write as usize
        } else {
            self.end as usize
        }
    }

    /// The histories of all entries in use, indexed by pool entry
    /// ([`Visit::find_or_insert_entry`]).
    pub fn histories_in_use_mut(&mut self) -> &mut [ContactHistory<R>] {
        let end = self.entries_written();
        let h = self.history.as_flattened_mut();
        let n = end.min(h.len());
        h.split_at_mut(n).0
    }

    /// Remove every contact of `owner` (they leave holes until the next sweep).
    pub fn clear_owner(&mut self, owner: usize) {
        let r = self.range(owner);
        self.clear_in(r, |_| true);
    }

    /// Clear all contacts of `owner`, and every contact elsewhere naming it.
    pub fn forget(&mut self, owner: usize) {
        self.clear_owner(owner);
        if let Some(code) = pack(Partner::Sphere(owner as u32).code()) {
            self.clear_in(0..self.end as usize, |c| c == code);
        }
    }

    /// Remove `owner`'s contact with `partner`, if any.
    pub fn drop_partner(&mut self, owner: usize, partner: Partner) {
        let Some(code) = pack(partner.code()) else {
            return;
        };
        let r = self.range(owner);
        self.clear_in(r, |c| c == code);
    }

    /// Remove `owner`'s contacts with the rover and with any of a clumped rover's spheres.
    pub fn drop_rover(&mut self, owner: usize) {
        let r = self.range(owner);
        self.clear_in(r, |c| is_rover_code(unpack(c)));
    }

    /// Make holes of the entries in `range` whose stored code satisfies `clear`.
    fn clear_in(&mut self, range: core::ops::Range<usize>, clear: impl Fn(StoredCode) -> bool) {
        let codes = self.partners.as_flattened_mut();
        let hist = self.history.as_flattened_mut();
        let r = range.start.min(codes.len())..range.end.min(codes.len());
        for (c, h) in codes
            .get_mut(r.clone())
            .unwrap_or(&mut [])
            .iter_mut()
            .zip(hist.get_mut(r).unwrap_or(&mut []))
        {
            if *c != EMPTY as StoredCode && clear(*c) {
                *c = EMPTY as StoredCode;
                *h = Self::EMPTY_HISTORY;
            }
        }
    }

    /// Append a contact to `owner`'s (used when loading a saved state, owner by owner in
    /// increasing order; outside a sweep).
    ///
    /// # Errors
    /// [`Capacity::Contacts`] when the pool is full; [`Capacity::ContactsPerParticle`]
    /// beyond [`MAX_PER_OWNER`] of one sphere; [`Capacity::Particles`] for a partner beyond
    /// the store, an owner beyond it, or one before the last owner appended to.
    pub fn append(&mut self, owner: usize, slot: ContactEntry<R>) -> Result<(), CapacityError> {
        self.settle();
        let code = pack(slot.partner).ok_or(Self::beyond())?;
        if owner >= N || owner + 1 < self.owners as usize {
            return Err(Self::beyond());
        }
        let end = self.end;
        if owner >= self.owners as usize {
            for s in self
                .start
                .iter_mut()
                .take(owner + 1)
                .skip(self.owners as usize)
            {
                *s = end;
            }
            self.owners = owner as u32 + 1;
        }
        let own = self.start.get(owner).copied().unwrap_or(0);
        let place = end.saturating_sub(own);
        if place as usize >= MAX_PER_OWNER {
            return Err(Self::owner_full());
        }
        let w = end as usize;
        let (Some(c), Some(h)) = (
            self.partners.as_flattened_mut().get_mut(w),
            self.history.as_flattened_mut().get_mut(w),
        ) else {
            return Err(Self::pool_full());
        };
        *c = code;
        *h = slot.history;
        self.end += 1;
        self.peak = self.peak.max(place + 1);
        self.pool_peak = self.pool_peak.max(self.end);
        Ok(())
    }

    /// The most contacts one sphere has held since the last [`Self::reset_peak`].
    pub fn peak(&self) -> usize {
        self.peak as usize
    }

    /// The most pool entries in use at once since the last [`Self::reset_peak`]: a store of
    /// any N · K ≥ this (and the same N) would have run identically; a smaller one stops
    /// with [`Capacity::Contacts`].
    pub fn pool_peak(&self) -> usize {
        self.pool_peak as usize
    }

    /// Restart [`Self::peak`] and [`Self::pool_peak`] from the contacts held now.
    pub fn reset_peak(&mut self) {
        self.peak = (0..self.owners as usize)
            .map(|i| self.range(i).len() as u32)
            .max()
            .unwrap_or(0);
        self.pool_peak = self.end;
    }

    /// Apply `f` to the partner code and history of every live contact; `f` returns the
    /// contact's new partner code (which must name a wall or the rover if the old one did,
    /// or a sphere of the store; a code that cannot be stored leaves the old one).
    pub fn for_each_entry_mut(&mut self, mut f: impl FnMut(u32, &mut ContactHistory<R>) -> u32) {
        let end = self.end as usize;
        let codes = self.partners.as_flattened_mut();
        let hist = self.history.as_flattened_mut();
        for (c, h) in codes
            .iter_mut()
            .zip(hist.iter_mut())
            .take(end)
            .filter(|(c, _)| **c != EMPTY as StoredCode)
        {
            let new = f(unpack(*c), h);
            if let Some(p) = pack(new) {
                *c = p;
            }
        }
    }

    /// Owners with runs in the pool as the last evaluation left it.
    pub(crate) fn held_owners(&self) -> usize {
        self.owners as usize
    }

    /// Entries in use as the last evaluation left them.
    pub(crate) fn held_end(&self) -> u32 {
        self.end
    }

    /// The entries after `owner`'s run in the pool as the last evaluation left it (those
    /// of the later owners): what a sweep that has just visited `owner` still has to read.
    pub(crate) fn held_after(&self, owner: usize) -> u32 {
        self.end.saturating_sub(self.range(owner).end as u32)
    }

    /// The history of `owner`'s contact with the partner of code `code` in the pool as the
    /// last evaluation left it (`None` if they did not touch). Reads only, so that several
    /// threads may look up at once outside a sweep (`world/sliced.rs`); the history a sweep
    /// would carry over for that contact.
    #[inline]
    pub(crate) fn held_history(&self, owner: usize, code: u32) -> Option<ContactHistory<R>> {
        let stored = pack(code)?;
        let r = self.range(owner);
        let k = self
            .codes()
            .get(r.clone())?
            .iter()
            .position(|c| *c == stored)?;
        self.histories().get(r.start + k).copied()
    }

    /// Replace the pool with `runs` (owners `0..owners` in increasing order, each run's
    /// entries after the last one's), as a sweep that entered the same contacts in the
    /// same order leaves it, and raise the peaks to `peaks` (the most entries of one
    /// sphere, of the pool): the sliced force evaluation, whose contacts were looked up
    /// with [`Self::held_history`] before. An entry beyond the pool is
    /// [`Capacity::Contacts`], a code that cannot be stored [`Capacity::Particles`]; either
    /// leaves the pool empty.
    pub(crate) fn rewrite<'a>(
        &mut self,
        owners: usize,
        runs: impl Iterator<Item = HeldRun<'a, R>>,
        peaks: (u32, u32),
    ) -> Result<(), CapacityError>
    where
        R: 'a,
    {
        self.settle();
        let result = self.write_runs(runs);
        match result {
            Ok(end) => {
                self.owners = owners.min(N) as u32;
                self.end = end;
                self.peak = self.peak.max(peaks.0);
                self.pool_peak = self.pool_peak.max(peaks.1);
                Ok(())
            }
            Err(e) => {
                self.owners = 0;
                self.end = 0;
                Err(e)
            }
        }
    }

    fn write_runs<'a>(
        &mut self,
        runs: impl Iterator<Item = HeldRun<'a, R>>,
    ) -> Result<u32, CapacityError>
    where
        R: 'a,
    {
        let codes = self.partners.as_flattened_mut();
        let hist = self.history.as_flattened_mut();
        let mut w = 0usize;
        for run in runs {
            for (i, at) in run.owners.zip(run.starts) {
                let Some(st) = self.start.get_mut(i) else {
                    return Err(Self::beyond());
                };
                *st = (w + *at as usize) as u32;
            }
            for (code, h) in run.codes.iter().zip(run.histories) {
                let (Some(c), Some(slot)) = (codes.get_mut(w), hist.get_mut(w)) else {
                    return Err(Self::pool_full());
                };
                *c = pack(*code).ok_or(Self::beyond())?;
                *slot = *h;
                w += 1;
            }
        }
        Ok(w as u32)
    }

    /// Number of live contacts.
    pub fn live(&self) -> usize {
        self.codes()
            .iter()
            .take(self.end as usize)
            .filter(|c| **c != EMPTY as StoredCode)
            .count()
    }
}

impl<R: Real, const N: usize, const K: usize> Default for ContactStore<R, N, K> {
    fn default() -> Self {
        Self::new()
    }
}

/// An open sweep of a [`ContactStore`] ([`ContactStore::sweep`]): owners are visited in
/// increasing order ([`Self::visit`]) and each visited owner's contacts entered through
/// its [`Visit`]; [`Self::finish`] closes the sweep. While the guard lives nothing else
/// reaches the store, and a contact can only be entered for the owner being visited.
///
/// Dropped without [`Self::finish`] (a failed step), it closes the sweep as
/// [`Self::finish`] of the owners visited so far would: those keep the contacts they
/// entered, the later ones have none.
///
/// ```compile_fail
/// use hop_core::contact::{Partner, store::ContactStore};
/// let mut s = ContactStore::<f64, 2, 2>::new();
/// let mut sweep = s.sweep();
/// let mut a = sweep.visit(0).unwrap();
/// let _b = sweep.visit(1).unwrap(); // one visit at a time
/// a.find_or_insert(Partner::Wall(0)).unwrap();
/// ```
#[must_use = "a sweep is closed by `finish`"]
pub struct Sweep<'s, R: Real, const N: usize, const K: usize> {
    store: &'s mut ContactStore<R, N, K>,
}

impl<R: Real, const N: usize, const K: usize> Sweep<'_, R, N, K> {
    /// Visit sphere `owner`: its old contacts become the ones the returned [`Visit`]
    /// finds; those it does not touch before the next visit end. Spheres skipped since
    /// the last visit lose their contacts.
    ///
    /// # Errors
    /// [`SweepError::OwnerOrder`] for an owner not after the last one visited;
    /// [`Capacity::Particles`] for one beyond the store; [`Capacity::ContactsPerParticle`]
    /// when the owner holds more than [`MAX_PER_OWNER`] contacts.
    #[inline]
    pub fn visit(&mut self, owner: usize) -> Result<Visit<'_, R, N, K>, SweepError> {
        self.store.visit(owner)?;
        Ok(Visit {
            store: self.store,
            owner,
        })
    }

    /// Entries written so far in the sweep.
    pub fn entries_written(&self) -> usize {
        self.store.entries_written()
    }

    /// Close the sweep: spheres `0..owners` have runs (those not visited, none).
    pub fn finish(self, owners: usize) {
        self.store.end_sweep(owners);
    }
}

impl<R: Real, const N: usize, const K: usize> Drop for Sweep<'_, R, N, K> {
    fn drop(&mut self) {
        self.store.settle();
    }
}

/// The owner a [`Sweep`] is visiting ([`Sweep::visit`]), through which its contacts of
/// this step are entered.
pub struct Visit<'v, R: Real, const N: usize, const K: usize> {
    store: &'v mut ContactStore<R, N, K>,
    owner: usize,
}

impl<R: Real, const N: usize, const K: usize> Visit<'_, R, N, K> {
    /// The sphere visited.
    pub fn owner(&self) -> usize {
        self.owner
    }

    /// The history of the owner's contact with `partner`, new (zeroed) if it did not
    /// touch it last step, and its place among the owner's contacts this step.
    ///
    /// # Errors
    /// [`Capacity::Contacts`] when the pool is full; [`Capacity::ContactsPerParticle`]
    /// beyond [`MAX_PER_OWNER`] contacts of one sphere; [`Capacity::Particles`] for a
    /// partner sphere beyond [`MAX_SPHERES`].
    #[inline]
    pub fn find_or_insert(
        &mut self,
        partner: Partner,
    ) -> Result<(usize, &mut ContactHistory<R>), CapacityError> {
        let (place, entry) = self.store.enter(self.owner, partner)?;
        match self.store.history.as_flattened_mut().get_mut(entry) {
            Some(h) => Ok((place, h)),
            None => Err(ContactStore::<R, N, K>::pool_full()),
        }
    }

    /// As [`Self::find_or_insert`], but returns the pool entry that holds the history
    /// (it stays there until the next sweep begins: [`ContactStore::histories_in_use_mut`]).
    ///
    /// # Errors
    /// As [`Self::find_or_insert`].
    #[inline]
    pub fn find_or_insert_entry(
        &mut self,
        partner: Partner,
    ) -> Result<(usize, usize), CapacityError> {
        self.store.enter(self.owner, partner)
    }
}

/// Where a force evaluation enters its contacts: a serial [`Sweep`] of the whole store, or
/// one part of a parallel one.
pub(crate) trait EnterContacts {
    /// The visited owner's handle.
    type Owner<'v>: EnterOwner
    where
        Self: 'v;
    /// Visit `owner` ([`Sweep::visit`]).
    fn visit_owner(&mut self, owner: usize) -> Result<Self::Owner<'_>, SweepError>;
    /// One past the last entry written.
    fn written_end(&self) -> usize;
}

/// A visited owner of [`EnterContacts`].
pub(crate) trait EnterOwner {
    /// Enter the owner's contact with `partner`; its pool entry
    /// ([`Visit::find_or_insert_entry`]).
    fn enter(&mut self, partner: Partner) -> Result<usize, CapacityError>;
}

impl<R: Real, const N: usize, const K: usize> EnterContacts for Sweep<'_, R, N, K> {
    type Owner<'v>
        = Visit<'v, R, N, K>
    where
        Self: 'v;
    fn visit_owner(&mut self, owner: usize) -> Result<Visit<'_, R, N, K>, SweepError> {
        self.visit(owner)
    }
    fn written_end(&self) -> usize {
        self.entries_written()
    }
}

impl<R: Real, const N: usize, const K: usize> EnterOwner for Visit<'_, R, N, K> {
    fn enter(&mut self, partner: Partner) -> Result<usize, CapacityError> {
        self.find_or_insert_entry(partner).map(|(_, e)| e)
    }
}

impl<'a, R: Real> EnterContacts for SweepPart<'a, R> {
    type Owner<'v>
        = PartVisit<'v, 'a, R>
    where
        Self: 'v;
    fn visit_owner(&mut self, owner: usize) -> Result<PartVisit<'_, 'a, R>, SweepError> {
        self.visit(owner)
    }
    fn written_end(&self) -> usize {
        (self.base + self.written) as usize
    }
}

impl<R: Real> EnterOwner for PartVisit<'_, '_, R> {
    fn enter(&mut self, partner: Partner) -> Result<usize, CapacityError> {
        self.find_or_insert_entry(partner)
    }
}

/// An open parallel sweep ([`ContactStore::parallel_sweep`]): the layout before it, and
/// the store it splits into parts ([`Self::parts`]). [`Self::finish`] closes it; dropped
/// without (a part failed), it leaves the store empty, as the parts' partial writes make
/// no runs.
pub(crate) struct ParallelSweep<'s, R: Real, const N: usize, const K: usize> {
    store: &'s mut ContactStore<R, N, K>,
    shift: u32,
    old_owners: u32,
    old_end: u32,
    open: bool,
}

impl<R: Real, const N: usize, const K: usize> ParallelSweep<'_, R, N, K> {
    /// Owners with runs before the sweep.
    pub(crate) fn old_owners(&self) -> usize {
        self.old_owners as usize
    }

    /// The old run end of `owner` (before the sweep's shift), for owners below
    /// `old_owners`.
    fn old_run_end(&self, owner: usize) -> u32 {
        if owner + 1 < self.old_owners as usize {
            self.store
                .start
                .get(owner + 1)
                .copied()
                .unwrap_or(self.old_end)
        } else {
            self.old_end
        }
    }

    /// Split the pool for a parallel sweep into one part per `(owners, entries)`: the
    /// owner ranges contiguous from 0 in increasing order, `entries` the contacts each
    /// part will enter, `last_old[k]` the last owner of part k below the old owner count
    /// that it will visit (for the part after it). Each part writes only its owners'
    /// starts and its own run of entries.
    pub(crate) fn parts<const M: usize>(
        &mut self,
        parts: &[(core::ops::Range<usize>, usize, Option<usize>)],
    ) -> heapless::Vec<SweepPart<'_, R>, M> {
        let plan = (self.shift, self.old_owners, self.old_end);
        let shift = plan.0 as usize;
        // Each part's first limit (the serial sweep's `limit` when it reaches the part) and
        // the old end of its last owner's run.
        let mut limit = plan.0;
        let mut firsts = heapless::Vec::<(u32, u32), M>::new();
        for (owners, _, last_old) in parts {
            let tail = if owners.end < plan.1 as usize {
                self.store.start.get(owners.end).copied().unwrap_or(plan.2)
            } else {
                plan.2
            };
            let _ = firsts.push((limit, tail));
            if let Some(j) = last_old {
                limit = limit.max(plan.0 + self.old_run_end(*j));
            }
        }
        let cap = ContactStore::<R, N, K>::CAPACITY;
        let store = &mut *self.store;
        let (lower_codes, upper_codes) = store.partners.as_flattened_mut().split_at_mut(shift);
        let (lower_hist, upper_hist) = store.history.as_flattened_mut().split_at_mut(shift);
        let (upper_codes, upper_hist) = (&*upper_codes, &*upper_hist);
        let mut codes_rest = lower_codes;
        let mut hist_rest = lower_hist;
        let mut starts_rest = store.start.as_mut_slice();
        let mut base = 0usize;
        let mut out = heapless::Vec::new();
        for ((owners, entries, _), (limit, tail)) in parts.iter().zip(firsts) {
            let n = (*entries).min(codes_rest.len()).min(hist_rest.len());
            let (codes, cr) = core::mem::take(&mut codes_rest).split_at_mut(n);
            let (hist, hr) = core::mem::take(&mut hist_rest).split_at_mut(n);
            codes_rest = cr;
            hist_rest = hr;
            let k = owners.len().min(starts_rest.len());
            let (starts, sr) = core::mem::take(&mut starts_rest).split_at_mut(k);
            starts_rest = sr;
            let _ = out.push(SweepPart {
                codes,
                hist,
                base: base as u32,
                written: 0,
                starts,
                first_owner: owners.start,
                next_owner: owners.start,
                tail,
                old_codes: upper_codes,
                old_hist: upper_hist,
                shift: plan.0,
                old_owners: plan.1,
                old_end: plan.2,
                limit,
                cap: cap as u32,
                old_len: 0,
                buf_codes: [EMPTY as StoredCode; MAX_PER_OWNER],
                buf_hist: [ContactStore::<R, N, K>::EMPTY_HISTORY; MAX_PER_OWNER],
                owner_start: 0,
                peak: 0,
                pool_peak: 0,
            });
            base += n;
        }
        out
    }

    /// Close the sweep of `owners` owners whose parts wrote `total` entries, with the
    /// parts' peaks.
    pub(crate) fn finish(mut self, owners: usize, total: usize, peaks: (u32, u32)) {
        let s = &mut *self.store;
        s.owners = owners.min(N) as u32;
        s.end = total.min(ContactStore::<R, N, K>::CAPACITY) as u32;
        s.sweep = SweepState::default();
        s.peak = s.peak.max(peaks.0);
        s.pool_peak = s.pool_peak.max(peaks.1);
        self.open = false;
    }
}

impl<R: Real, const N: usize, const K: usize> Drop for ParallelSweep<'_, R, N, K> {
    fn drop(&mut self) {
        if self.open {
            let s = &mut *self.store;
            s.owners = 0;
            s.end = 0;
            s.sweep = SweepState::default();
        }
    }
}

/// One part of a parallel sweep: a contiguous range of owners, visited in increasing order
/// as in [`Sweep::visit`], their contacts entered through the [`PartVisit`] into the part's
/// own run of entries. The entries, starts and peaks it writes are those
/// the serial sweep writes.
pub(crate) struct SweepPart<'a, R: Real> {
    codes: &'a mut [StoredCode],
    hist: &'a mut [ContactHistory<R>],
    /// Pool entry of `codes[0]`.
    base: u32,
    written: u32,
    /// Starts of the owners `first_owner..`.
    starts: &'a mut [u32],
    first_owner: usize,
    next_owner: usize,
    /// Old end of the run of the part's last owner (the next part's first start).
    tail: u32,
    /// The moved pool above the written part (entries `shift..`), read only.
    old_codes: &'a [StoredCode],
    old_hist: &'a [ContactHistory<R>],
    shift: u32,
    old_owners: u32,
    old_end: u32,
    limit: u32,
    cap: u32,
    old_len: u32,
    buf_codes: [StoredCode; MAX_PER_OWNER],
    buf_hist: [ContactHistory<R>; MAX_PER_OWNER],
    owner_start: u32,
    peak: u32,
    pool_peak: u32,
}

impl<'a, R: Real> SweepPart<'a, R> {
    fn beyond(&self) -> CapacityError {
        CapacityError {
            what: Capacity::Particles,
            limit: self.cap,
        }
    }

    /// Set the starts of the owners `from..to` (not visited) to the write position.
    fn skip(&mut self, from: usize, to: usize) {
        let w = self.base + self.written;
        let (a, b) = (
            from.saturating_sub(self.first_owner),
            to.saturating_sub(self.first_owner),
        );
        for s in self.starts.iter_mut().take(b).skip(a) {
            *s = w;
        }
    }

    /// Old start of `owner` (a start of this part not yet rewritten, or the tail).
    fn old_start(&self, owner: usize) -> u32 {
        match owner.checked_sub(self.first_owner) {
            Some(k) if k < self.starts.len() => self.starts.get(k).copied().unwrap_or(0),
            _ => self.tail,
        }
    }

    /// [`Sweep::visit`] within the part.
    ///
    /// # Errors
    /// [`SweepError::OwnerOrder`] for an owner not after the last one visited or beyond
    /// the part's; [`Capacity::ContactsPerParticle`] as [`Sweep::visit`].
    pub(crate) fn visit(&mut self, owner: usize) -> Result<PartVisit<'_, 'a, R>, SweepError> {
        if owner < self.next_owner || owner >= self.first_owner + self.starts.len() {
            return Err(SweepError::OwnerOrder {
                owner: owner as u32,
                next: self.next_owner as u32,
            });
        }
        self.skip(self.next_owner, owner);
        let (s, e) = if owner < self.old_owners as usize {
            let s = self.old_start(owner);
            let e = if owner + 1 < self.old_owners as usize {
                self.old_start(owner + 1)
            } else {
                self.old_end
            };
            (s + self.shift, e.max(s) + self.shift)
        } else {
            (self.limit, self.limit)
        };
        let mut n = 0;
        let r = (s - self.shift) as usize..(e - self.shift) as usize;
        for (c, h) in self
            .old_codes
            .get(r.clone())
            .unwrap_or(&[])
            .iter()
            .zip(self.old_hist.get(r).unwrap_or(&[]))
            .filter(|(c, _)| **c != EMPTY as StoredCode)
        {
            let (Some(oc), Some(oh)) = (self.buf_codes.get_mut(n), self.buf_hist.get_mut(n)) else {
                return Err(CapacityError {
                    what: Capacity::ContactsPerParticle,
                    limit: MAX_PER_OWNER as u32,
                }
                .into());
            };
            *oc = *c;
            *oh = *h;
            n += 1;
        }
        let w = self.base + self.written;
        if let Some(st) = owner
            .checked_sub(self.first_owner)
            .and_then(|k| self.starts.get_mut(k))
        {
            *st = w;
        }
        self.owner_start = w;
        self.next_owner = owner + 1;
        self.old_len = n as u32;
        self.limit = e.max(self.limit);
        Ok(PartVisit { part: self })
    }

    /// [`Visit::find_or_insert_entry`] within the part for the visited owner: the pool
    /// entry of its contact with `partner`.
    fn enter(&mut self, partner: Partner) -> Result<usize, CapacityError> {
        let code = pack(partner.code()).ok_or(self.beyond())?;
        let w = self.base + self.written;
        let place = w.saturating_sub(self.owner_start) as usize;
        if place >= MAX_PER_OWNER {
            return Err(CapacityError {
                what: Capacity::ContactsPerParticle,
                limit: MAX_PER_OWNER as u32,
            });
        }
        if w >= self.limit {
            return Err(CapacityError {
                what: Capacity::Contacts,
                limit: self.cap,
            });
        }
        let old = self
            .buf_codes
            .iter()
            .take(self.old_len as usize)
            .position(|c| *c == code)
            .and_then(|k| self.buf_hist.get(k).copied())
            .unwrap_or(ContactHistory::NEW);
        let k = self.written as usize;
        let (Some(c), Some(h)) = (self.codes.get_mut(k), self.hist.get_mut(k)) else {
            return Err(CapacityError {
                what: Capacity::Contacts,
                limit: self.cap,
            });
        };
        *c = code;
        *h = old;
        let in_use = w + 1 + self.cap.saturating_sub(self.limit);
        self.pool_peak = self.pool_peak.max(in_use);
        self.peak = self.peak.max(place as u32 + 1);
        self.written += 1;
        Ok(w as usize)
    }

    /// Close the part: the owners after the last visited one get empty runs. Returns the
    /// part's peaks (most entries of one owner, most pool entries in use).
    pub(crate) fn finish(&mut self) -> (u32, u32) {
        let end = self.first_owner + self.starts.len();
        self.skip(self.next_owner, end);
        self.next_owner = end;
        (self.peak, self.pool_peak)
    }
}

/// The owner a [`SweepPart`] is visiting ([`SweepPart::visit`]).
pub(crate) struct PartVisit<'v, 'a, R: Real> {
    part: &'v mut SweepPart<'a, R>,
}

impl<R: Real> PartVisit<'_, '_, R> {
    /// [`Visit::find_or_insert_entry`] within the part: the pool entry of the owner's
    /// contact with `partner`.
    ///
    /// # Errors
    /// As [`Visit::find_or_insert`].
    pub(crate) fn find_or_insert_entry(
        &mut self,
        partner: Partner,
    ) -> Result<usize, CapacityError> {
        self.part.enter(partner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One step of a world's sweep: `contacts[i]` are the partners owner i touches.
    fn sweep<const N: usize, const K: usize>(
        s: &mut ContactStore<f64, N, K>,
        contacts: &[&[Partner]],
    ) -> Result<(), SweepError> {
        let mut sweep = s.sweep();
        for (i, ps) in contacts.iter().enumerate() {
            if ps.is_empty() {
                continue;
            }
            let mut visit = sweep.visit(i)?;
            for p in *ps {
                visit.find_or_insert(*p)?.1.tangential.spring += 1.0;
            }
        }
        sweep.finish(contacts.len());
        Ok(())
    }

    fn spring<const N: usize, const K: usize>(
        s: &ContactStore<f64, N, K>,
        owner: usize,
        p: Partner,
    ) -> Option<f64> {
        s.entries(owner)
            .find(|c| c.partner == p.code())
            .map(|c| c.history.tangential.spring)
    }

    #[test]
    fn partner_codes_round_trip() {
        for p in [
            Partner::Sphere(0),
            Partner::Sphere(70000),
            Partner::Wall(0),
            Partner::Wall(2),
            Partner::Rover,
            Partner::RoverSphere(0),
            Partner::RoverSphere(MAX_ROVER_SPHERES as u16 - 1),
        ] {
            assert_eq!(Partner::from_code(p.code()), Some(p));
        }
        assert_eq!(Partner::from_code(0), None);
        // The codes bed files store keep their values: spheres index + 1, walls and the
        // smooth rover at the top of the range.
        assert_eq!(Partner::Sphere(7).code(), 8);
        assert_eq!(Partner::Rover.code(), u32::MAX - 8);
        assert_eq!(Partner::Wall(0).code(), u32::MAX - 4);
        assert_eq!(Partner::RoverSphere(0).code(), u32::MAX - 8 - 1024);
        assert!((1..4).all(|d| Partner::from_code(u32::MAX - 8 + d).is_none()));
        assert!(is_rover_code(Partner::Rover.code()));
        assert!(is_rover_code(Partner::RoverSphere(5).code()));
        assert!(!is_rover_code(Partner::Wall(0).code()));
        assert!(!is_rover_code(
            Partner::Sphere(MAX_SPHERES as u32 - 1).code()
        ));
        assert_eq!(MAX_SPHERES, 64502);
    }

    #[test]
    fn stored_codes_round_trip_and_refuse_spheres_beyond_the_store() {
        for p in [
            Partner::Sphere(0),
            Partner::Sphere(MAX_SPHERES as u32 - 1),
            Partner::Wall(0),
            Partner::Wall(1),
            Partner::Wall(2),
            Partner::Rover,
            Partner::RoverSphere(0),
            Partner::RoverSphere(1023),
        ] {
            let stored = pack(p.code()).unwrap();
            assert_eq!(Partner::from_code(unpack(stored)), Some(p));
        }
        assert_eq!(pack(0), Some(0));
        assert_eq!(pack(Partner::Sphere(MAX_SPHERES as u32).code()), None);
        assert_eq!(pack(Partner::Sphere(70000).code()), None);
        let mut s = ContactStore::<f32, 2, 2>::new();
        let mut sweep = s.sweep();
        assert_eq!(
            sweep
                .visit(0)
                .unwrap()
                .find_or_insert(Partner::Sphere(70000))
                .unwrap_err()
                .what,
            Capacity::Particles
        );
        sweep.finish(2);
        assert_eq!(s.live(), 0);
        // A 16-bit code and two f32 per entry: 10 bytes, no padding in the pool.
        assert_eq!(entry_bytes::<f32>(), 10);
        // Per sphere: K entries of 10 B and its start (4 B).
        let size = |n: usize, k: usize| match (n, k) {
            (100, 5) => core::mem::size_of::<ContactStore<f32, 100, 5>>(),
            (100, 6) => core::mem::size_of::<ContactStore<f32, 100, 6>>(),
            _ => core::mem::size_of::<ContactStore<f32, 101, 6>>(),
        };
        assert_eq!(size(101, 6) - size(100, 6), 6 * 10 + 4);
        assert_eq!(size(100, 6) - size(100, 5), 100 * 10);
    }

    /// Histories persist while a contact is touched, end when it is not, and a contact
    /// that comes back starts from zero; each owner's entries are its own.
    #[test]
    fn histories_follow_their_contacts_through_sweeps() {
        let mut s = ContactStore::<f64, 3, 2>::new();
        let (a, b, w) = (Partner::Sphere(1), Partner::Sphere(2), Partner::Wall(0));
        sweep(&mut s, &[&[a, w], &[b], &[]]).unwrap();
        sweep(&mut s, &[&[a, w], &[b], &[w]]).unwrap();
        assert_eq!(spring(&s, 0, a), Some(2.0));
        assert_eq!(spring(&s, 0, w), Some(2.0));
        assert_eq!(spring(&s, 1, b), Some(2.0));
        assert_eq!(spring(&s, 2, w), Some(1.0));
        assert_eq!(s.live(), 4);
        // Owner 0 lets go of the wall, owner 1 skips a step (inactive): both end.
        sweep(&mut s, &[&[a], &[], &[w]]).unwrap();
        assert_eq!(spring(&s, 0, a), Some(3.0));
        assert_eq!(spring(&s, 0, w), None);
        assert!(!s.has_contacts(1));
        assert_eq!(spring(&s, 2, w), Some(2.0));
        sweep(&mut s, &[&[a, w], &[b], &[w]]).unwrap();
        assert_eq!(spring(&s, 0, w), Some(1.0), "a new contact");
        assert_eq!(spring(&s, 1, b), Some(1.0), "a new contact");
        assert_eq!(s.live(), 4);
        assert_eq!(s.peak(), 2);
    }

    /// The pool holds N · K entries; one more is a typed error, and `pool_peak` is the
    /// smallest pool that would have held the same sweeps.
    #[test]
    fn a_full_pool_is_a_typed_error_and_the_pool_peak_sizes_it() {
        let (a, w0, w1) = (Partner::Sphere(1), Partner::Wall(0), Partner::Wall(1));
        let steps: [&[&[Partner]]; 3] =
            [&[&[a, w0], &[w0]], &[&[a, w0, w1], &[w0]], &[&[a], &[w0]]];
        let mut big = ContactStore::<f64, 2, 4>::new();
        for st in steps {
            sweep(&mut big, st).unwrap();
        }
        assert_eq!(big.peak(), 3);
        assert_eq!(big.pool_peak(), 4);
        // A pool of exactly pool_peak entries (2 × 2) runs the same.
        let mut fits = ContactStore::<f64, 2, 2>::new();
        for st in steps {
            sweep(&mut fits, st).unwrap();
        }
        assert!(fits.entries(0).eq(big.entries(0)) && fits.entries(1).eq(big.entries(1)));
        // One entry fewer (a pool of 3) fails on the step that needed 4.
        let mut small = ContactStore::<f64, 3, 1>::new();
        sweep(&mut small, steps[0]).unwrap();
        assert_eq!(
            sweep(&mut small, steps[1]).unwrap_err(),
            SweepError::Capacity(CapacityError {
                what: Capacity::Contacts,
                limit: 3
            })
        );
    }

    #[test]
    fn one_sphere_beyond_max_per_owner_is_a_typed_error() {
        let mut s = ContactStore::<f64, 40, 2>::new();
        let many: [Partner; MAX_PER_OWNER + 1] =
            core::array::from_fn(|k| Partner::Sphere(k as u32 + 1));
        assert_eq!(
            sweep(&mut s, &[&many]).unwrap_err(),
            SweepError::Capacity(CapacityError {
                what: Capacity::ContactsPerParticle,
                limit: MAX_PER_OWNER as u32
            })
        );
    }

    /// An owner visited out of order is a typed error, one beyond the store a capacity;
    /// visits outside a sweep and finds for another owner cannot be written (the guard
    /// and its visit are the only ways in).
    #[test]
    fn the_sweep_refuses_owners_out_of_order() {
        let mut s = ContactStore::<f64, 3, 2>::new();
        let mut sweep = s.sweep();
        sweep.visit(1).unwrap();
        assert_eq!(
            sweep.visit(0).err(),
            Some(SweepError::OwnerOrder { owner: 0, next: 2 }),
        );
        assert_eq!(
            sweep.visit(1).err(),
            Some(SweepError::OwnerOrder { owner: 1, next: 2 }),
            "twice"
        );
        assert_eq!(
            sweep.visit(3).err(),
            Some(SweepError::Capacity(CapacityError {
                what: Capacity::Particles,
                limit: 3
            })),
            "beyond the store"
        );
        sweep.visit(2).unwrap();
        sweep.finish(3);
        assert_eq!(s.live(), 0);
    }

    /// A sweep dropped without `finish` (a failed step) closes as `finish` of the owners
    /// visited: they keep what they entered, the later ones have nothing, and the next
    /// sweep starts from there.
    #[test]
    fn a_dropped_sweep_leaves_the_store_consistent() {
        let mut s = ContactStore::<f64, 3, 2>::new();
        let (a, w) = (Partner::Sphere(1), Partner::Wall(0));
        sweep(&mut s, &[&[a, w], &[w], &[w]]).unwrap();
        {
            let mut sw = s.sweep();
            sw.visit(0)
                .unwrap()
                .find_or_insert(a)
                .unwrap()
                .1
                .tangential
                .spring += 1.0;
            assert_eq!(sw.entries_written(), 1);
        }
        assert_eq!(spring(&s, 0, a), Some(2.0));
        assert_eq!(spring(&s, 0, w), None);
        assert!(!s.has_contacts(1) && !s.has_contacts(2));
        assert_eq!(s.live(), 1);
        // A guard forgotten outright is closed the same way by the next use of the store.
        let mut sw = s.sweep();
        sw.visit(0).unwrap().find_or_insert(a).unwrap();
        core::mem::forget(sw);
        sweep(&mut s, &[&[a], &[w]]).unwrap();
        assert_eq!(spring(&s, 0, a), Some(3.0));
        assert_eq!(spring(&s, 1, w), Some(1.0));
        assert_eq!(s.live(), 2);
    }

    /// Removals leave holes that the next sweep drops; `forget` clears a sphere's own
    /// contacts and every contact naming it; loaded contacts are found by the next sweep.
    #[test]
    fn removals_and_loading() {
        let mut s = ContactStore::<f64, 3, 2>::new();
        let (s1, s2, r) = (Partner::Sphere(1), Partner::Sphere(2), Partner::Rover);
        sweep(&mut s, &[&[s1, r], &[s2, r], &[]]).unwrap();
        s.drop_partner(0, r);
        assert_eq!(s.live(), 3);
        s.forget(1);
        assert_eq!(s.live(), 0);
        sweep(&mut s, &[&[s1], &[], &[]]).unwrap();
        assert_eq!(spring(&s, 0, s1), Some(1.0), "a new contact after forget");

        let mut t = ContactStore::<f64, 3, 2>::new();
        let slot = |p: Partner, x: f64| ContactEntry {
            partner: p.code(),
            history: ContactHistory {
                tangential: crate::contact::tangential::TangentialState { spring: x },
                ..ContactHistory::NEW
            },
        };
        t.append(0, slot(s1, 5.0)).unwrap();
        t.append(2, slot(r, 7.0)).unwrap();
        assert!(t.append(1, slot(r, 1.0)).is_err(), "out of order");
        assert_eq!(t.entries(2).count(), 1);
        assert!(!t.has_contacts(1));
        t.reset_peak();
        assert_eq!((t.peak(), t.pool_peak()), (1, 2));
        sweep(&mut t, &[&[s1], &[], &[r]]).unwrap();
        assert_eq!(spring(&t, 0, s1), Some(6.0));
        assert_eq!(spring(&t, 2, r), Some(8.0));
        // A pool of one entry takes one loaded contact, not two.
        let mut one = ContactStore::<f64, 1, 1>::new();
        one.append(0, slot(r, 1.0)).unwrap();
        assert_eq!(
            one.append(0, slot(Partner::Wall(0), 1.0)),
            Err(CapacityError {
                what: Capacity::Contacts,
                limit: 1
            })
        );
    }
}
