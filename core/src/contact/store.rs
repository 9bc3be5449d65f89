//! Per-contact history in fixed memory: K slots per sphere, each naming its partner.
//!
//! A contact between spheres i < j lives in i's slots; contacts with walls and the
//! rover live in the sphere's slots. A slot lives from first touch to separation.

use crate::error::{Capacity, CapacityError};
use crate::math::Real;

/// Tangential spring and rolling moment of one contact.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct ContactHistory<R: Real> {
    /// Signed tangential spring length ξ along t = ẑ × n (m).
    pub tangential_spring: R,
    /// Accumulated rolling moment M_r on the owner (N m).
    pub rolling_moment: R,
}

/// Who is on the other side of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Partner {
    /// Another sphere (index).
    Sphere(u32),
    /// A wall of the box (0 floor, 1 left, 2 right).
    Wall(u8),
    /// The rover.
    Rover,
}

const EMPTY: u32 = 0;
const ROVER: u32 = u32::MAX - 8;
const WALL0: u32 = u32::MAX - 4;

impl Partner {
    /// Compact code stored in a slot (0 means empty).
    #[inline]
    pub const fn code(self) -> u32 {
        match self {
            Partner::Sphere(j) => j + 1,
            Partner::Wall(w) => WALL0 + w as u32,
            Partner::Rover => ROVER,
        }
    }
    /// Decode a slot's code.
    #[inline]
    pub const fn from_code(c: u32) -> Option<Self> {
        if c == EMPTY {
            None
        } else if c == ROVER {
            Some(Partner::Rover)
        } else if c >= WALL0 {
            Some(Partner::Wall((c - WALL0) as u8))
        } else {
            Some(Partner::Sphere(c - 1))
        }
    }
}

/// One history slot, as read from the store (the store keeps partners and histories in
/// arrays of their own, so that a 16-bit partner code costs no padding).
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct ContactSlot<R: Real> {
    /// Partner code ([`Partner::code`]; 0 = empty slot).
    pub partner: u32,
    /// History of the contact.
    pub history: ContactHistory<R>,
}

/// A partner code as stored: 16 bits. Sphere codes (index + 1) are below
/// [`MAX_SPHERES`] + 1; the few wall and rover codes at the top of the 32-bit range map to
/// the top of the 16-bit range.
type StoredCode = u16;

/// Most spheres a store can name (sphere codes must stay below the wall and rover codes).
pub const MAX_SPHERES: usize = (StoredCode::MAX as u32 - (u32::MAX - ROVER)) as usize - 1;

/// Distance between a special (wall, rover) code and its stored form.
const SPECIAL_SHIFT: u32 = u32::MAX - StoredCode::MAX as u32;

/// The stored form of a partner code (None: a sphere index beyond [`MAX_SPHERES`]).
#[inline]
const fn pack(code: u32) -> Option<StoredCode> {
    if code >= ROVER {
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
    if c >= ROVER - SPECIAL_SHIFT {
        c + SPECIAL_SHIFT
    } else {
        c
    }
}

/// Bytes of one contact slot in a store of precision `R`: a 16-bit partner code and its
/// history.
pub const fn slot_bytes<R: Real>() -> usize {
    core::mem::size_of::<StoredCode>() + core::mem::size_of::<ContactHistory<R>>()
}

/// K history slots for each of N spheres.
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct ContactStore<R: Real, const N: usize, const K: usize> {
    /// Stored partner codes (0 = empty slot).
    partners: [[StoredCode; K]; N],
    /// Histories of the slots of `partners`.
    history: [[ContactHistory<R>; K]; N],
    /// Highest slot index + 1 any sphere has filled since the last [`Self::reset_peak`]:
    /// a store with only this many slots per sphere would have held every contact.
    peak: usize,
}

impl<R: Real, const N: usize, const K: usize> ContactStore<R, N, K> {
    const EMPTY_HISTORY: ContactHistory<R> = ContactHistory {
        tangential_spring: R::ZERO,
        rolling_moment: R::ZERO,
    };
    const _K_FITS_A_MASK: () = assert!(K >= 1 && K <= 32, "K must be in 1..=32");
    const _N_FITS_A_CODE: () = assert!(N <= MAX_SPHERES, "N must be at most MAX_SPHERES");

    /// An empty store.
    pub const fn new() -> Self {
        let () = Self::_K_FITS_A_MASK;
        let () = Self::_N_FITS_A_CODE;
        ContactStore {
            partners: [[EMPTY as StoredCode; K]; N],
            history: [[Self::EMPTY_HISTORY; K]; N],
            peak: 0,
        }
    }

    /// Empty every slot, in place (no temporary store on the stack: a host world's store
    /// is megabytes, more than a worker thread's stack).
    pub fn clear(&mut self) {
        self.clear_where(|_| true);
        self.peak = 0;
    }

    /// Slots of sphere `owner` in slot order, empty ones included (none if out of range).
    pub fn slots(&self, owner: usize) -> impl Iterator<Item = ContactSlot<R>> + '_ {
        let codes = self
            .partners
            .get(owner)
            .map(|r| r.as_slice())
            .unwrap_or(&[]);
        let hist = self.history.get(owner).map(|r| r.as_slice()).unwrap_or(&[]);
        codes.iter().zip(hist).map(|(c, h)| ContactSlot {
            partner: unpack(*c),
            history: *h,
        })
    }

    /// True when `owner` holds at least one live contact.
    pub fn has_contacts(&self, owner: usize) -> bool {
        self.partners
            .get(owner)
            .is_some_and(|r| r.iter().any(|c| *c != EMPTY as StoredCode))
    }

    /// Index of the slot holding `partner` for `owner`, creating it (zeroed history) if new.
    ///
    /// # Errors
    /// [`Capacity::ContactsPerParticle`] when all K slots are taken;
    /// [`Capacity::Particles`] for an owner or partner sphere beyond the store.
    #[inline]
    pub fn find_or_insert(
        &mut self,
        owner: usize,
        partner: Partner,
    ) -> Result<(usize, &mut ContactHistory<R>), CapacityError> {
        let full = CapacityError {
            what: Capacity::ContactsPerParticle,
            limit: K as u32,
        };
        let beyond = CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        };
        let code = pack(partner.code()).ok_or(beyond)?;
        let (Some(codes), Some(hist)) = (self.partners.get_mut(owner), self.history.get_mut(owner))
        else {
            return Err(beyond);
        };
        let mut free = None;
        let mut found = None;
        for (s, c) in codes.iter().enumerate() {
            if *c == code {
                found = Some(s);
                break;
            }
            if *c == EMPTY as StoredCode && free.is_none() {
                free = Some(s);
            }
        }
        let s = match (found, free) {
            (Some(s), _) => s,
            (None, Some(s)) => {
                self.peak = self.peak.max(s + 1);
                if let (Some(c), Some(h)) = (codes.get_mut(s), hist.get_mut(s)) {
                    *c = code;
                    *h = ContactHistory::default();
                }
                s
            }
            (None, None) => return Err(full),
        };
        match hist.get_mut(s) {
            Some(h) => Ok((s, h)),
            None => Err(full),
        }
    }

    /// Clear every slot of `owner` whose bit is not set in `touched` (contacts that ended).
    #[inline]
    pub fn retain(&mut self, owner: usize, touched: u32) {
        if let (Some(codes), Some(hist)) =
            (self.partners.get_mut(owner), self.history.get_mut(owner))
        {
            for (s, (c, h)) in codes.iter_mut().zip(hist.iter_mut()).enumerate() {
                if touched & (1u32 << s) == 0 {
                    *c = EMPTY as StoredCode;
                    *h = Self::EMPTY_HISTORY;
                }
            }
        }
    }

    /// Clear all slots of `owner`, and every slot elsewhere naming it.
    pub fn forget(&mut self, owner: usize) {
        self.retain(owner, 0);
        if let Some(code) = pack(Partner::Sphere(owner as u32).code()) {
            self.clear_where(|c| c == code);
        }
    }

    /// Clear `owner`'s slot naming `partner`, if any.
    pub fn drop_partner(&mut self, owner: usize, partner: Partner) {
        let Some(code) = pack(partner.code()) else {
            return;
        };
        if let (Some(codes), Some(hist)) =
            (self.partners.get_mut(owner), self.history.get_mut(owner))
        {
            for (c, h) in codes.iter_mut().zip(hist.iter_mut()) {
                if *c == code {
                    *c = EMPTY as StoredCode;
                    *h = Self::EMPTY_HISTORY;
                }
            }
        }
    }

    /// Clear every slot whose stored code satisfies `clear`.
    fn clear_where(&mut self, clear: impl Fn(StoredCode) -> bool) {
        for (c, h) in self
            .partners
            .iter_mut()
            .flatten()
            .zip(self.history.iter_mut().flatten())
        {
            if clear(*c) {
                *c = EMPTY as StoredCode;
                *h = Self::EMPTY_HISTORY;
            }
        }
    }

    /// Overwrite a slot (used when loading a saved state).
    ///
    /// # Errors
    /// [`Capacity::ContactsPerParticle`] for a slot or owner beyond the store;
    /// [`Capacity::Particles`] for a partner sphere beyond it.
    pub fn set(
        &mut self,
        owner: usize,
        s: usize,
        slot: ContactSlot<R>,
    ) -> Result<(), CapacityError> {
        let cap = CapacityError {
            what: Capacity::ContactsPerParticle,
            limit: K as u32,
        };
        let code = pack(slot.partner).ok_or(CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        })?;
        let c = self
            .partners
            .get_mut(owner)
            .and_then(|r| r.get_mut(s))
            .ok_or(cap)?;
        let h = self
            .history
            .get_mut(owner)
            .and_then(|r| r.get_mut(s))
            .ok_or(cap)?;
        *c = code;
        *h = slot.history;
        Ok(())
    }

    /// The most slots per sphere this store has needed since the last
    /// [`Self::reset_peak`]: the highest slot index filled, plus one. A new contact takes
    /// the lowest free slot, so a store of `K' ≥ peak` slots would have held the same
    /// contacts in the same slots.
    pub fn peak(&self) -> usize {
        self.peak
    }

    /// Restart [`Self::peak`] from the slots in use now.
    pub fn reset_peak(&mut self) {
        self.peak = self
            .partners
            .iter()
            .filter_map(|row| row.iter().rposition(|c| *c != EMPTY as StoredCode))
            .map(|s| s + 1)
            .max()
            .unwrap_or(0);
    }

    /// Apply `f` to the partner code and history of every live slot; `f` returns the
    /// slot's new partner code (which must name a wall or the rover if the old one did, or
    /// a sphere of the store; a code that cannot be stored leaves the old one).
    pub fn for_each_slot_mut(&mut self, mut f: impl FnMut(u32, &mut ContactHistory<R>) -> u32) {
        for (c, h) in self
            .partners
            .iter_mut()
            .flatten()
            .zip(self.history.iter_mut().flatten())
            .filter(|(c, _)| **c != EMPTY as StoredCode)
        {
            let new = f(unpack(*c), h);
            if let Some(p) = pack(new) {
                *c = p;
            }
        }
    }

    /// Number of live contacts.
    pub fn live(&self) -> usize {
        self.partners
            .iter()
            .flatten()
            .filter(|c| **c != EMPTY as StoredCode)
            .count()
    }
}

impl<R: Real, const N: usize, const K: usize> Default for ContactStore<R, N, K> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn partner_codes_round_trip() {
        for p in [
            Partner::Sphere(0),
            Partner::Sphere(70000),
            Partner::Wall(0),
            Partner::Wall(2),
            Partner::Rover,
        ] {
            assert_eq!(Partner::from_code(p.code()), Some(p));
        }
        assert_eq!(Partner::from_code(0), None);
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
        ] {
            let stored = pack(p.code()).unwrap();
            assert_eq!(Partner::from_code(unpack(stored)), Some(p));
        }
        assert_eq!(pack(0), Some(0));
        assert_eq!(pack(Partner::Sphere(MAX_SPHERES as u32).code()), None);
        assert_eq!(pack(Partner::Sphere(70000).code()), None);
        let mut s = ContactStore::<f32, 2, 2>::new();
        assert_eq!(
            s.find_or_insert(0, Partner::Sphere(70000))
                .unwrap_err()
                .what,
            Capacity::Particles
        );
        assert_eq!(s.live(), 0);
        // A 16-bit code and two f32 per slot: 10 bytes, no padding in the store.
        assert_eq!(slot_bytes::<f32>(), 10);
        assert_eq!(
            core::mem::size_of::<ContactStore<f32, 100, 6>>(),
            100 * 6 * 10 + core::mem::size_of::<usize>()
        );
    }
    #[test]
    fn overflow_is_a_typed_error_and_history_persists() {
        let mut s = ContactStore::<f64, 2, 2>::new();
        s.find_or_insert(0, Partner::Sphere(1))
            .unwrap()
            .1
            .tangential_spring = 1.0;
        s.find_or_insert(0, Partner::Wall(0)).unwrap();
        assert_eq!(
            s.find_or_insert(0, Partner::Sphere(1))
                .unwrap()
                .1
                .tangential_spring,
            1.0
        );
        assert_eq!(
            s.find_or_insert(0, Partner::Wall(1)).unwrap_err(),
            CapacityError {
                what: Capacity::ContactsPerParticle,
                limit: 2
            }
        );
        s.retain(0, 0b10);
        assert_eq!(s.live(), 1);
        assert_eq!(
            s.find_or_insert(0, Partner::Sphere(1))
                .unwrap()
                .1
                .tangential_spring,
            0.0,
            "new contact"
        );
    }
    #[test]
    fn the_peak_is_the_fewest_slots_that_would_have_held_every_contact() {
        let mut s = ContactStore::<f64, 3, 4>::new();
        assert_eq!(s.peak(), 0);
        for p in [Partner::Wall(0), Partner::Sphere(2), Partner::Rover] {
            s.find_or_insert(1, p).unwrap();
        }
        s.find_or_insert(0, Partner::Sphere(1)).unwrap();
        assert_eq!(s.peak(), 3);
        // Slot 0 of sphere 1 frees and is refilled first: the peak stays.
        s.retain(1, 0b110);
        s.find_or_insert(1, Partner::Wall(1)).unwrap();
        assert_eq!(s.peak(), 3);
        // A store of `peak` slots holds the same contacts in the same slots.
        let mut t = ContactStore::<f64, 3, 3>::new();
        for p in [Partner::Wall(0), Partner::Sphere(2), Partner::Rover] {
            t.find_or_insert(1, p).unwrap();
        }
        t.retain(1, 0b110);
        assert_eq!(t.find_or_insert(1, Partner::Wall(1)).unwrap().0, 0);
        assert!(t.slots(1).eq(s.slots(1).take(3)));
        // Reset: from the slots in use now (sphere 1's highest live slot is index 2).
        s.reset_peak();
        assert_eq!(s.peak(), 3);
        s.retain(1, 0b001);
        s.reset_peak();
        assert_eq!(s.peak(), 1);
        s.retain(0, 0);
        s.retain(1, 0);
        s.reset_peak();
        assert_eq!(s.peak(), 0);
    }
}
