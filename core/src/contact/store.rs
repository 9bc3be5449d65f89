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

/// One history slot.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct ContactSlot<R: Real> {
    /// Partner code (0 = empty slot).
    pub partner: u32,
    /// History of the contact.
    pub history: ContactHistory<R>,
}

/// K history slots for each of N spheres.
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct ContactStore<R: Real, const N: usize, const K: usize> {
    slots: [[ContactSlot<R>; K]; N],
    /// Highest slot index + 1 any sphere has filled since the last [`Self::reset_peak`]:
    /// a store with only this many slots per sphere would have held every contact.
    peak: usize,
}

impl<R: Real, const N: usize, const K: usize> ContactStore<R, N, K> {
    const EMPTY_SLOT: ContactSlot<R> = ContactSlot {
        partner: EMPTY,
        history: ContactHistory {
            tangential_spring: R::ZERO,
            rolling_moment: R::ZERO,
        },
    };
    const _K_FITS_A_MASK: () = assert!(K >= 1 && K <= 32, "K must be in 1..=32");

    /// An empty store.
    pub const fn new() -> Self {
        let () = Self::_K_FITS_A_MASK;
        ContactStore {
            slots: [[Self::EMPTY_SLOT; K]; N],
            peak: 0,
        }
    }

    /// Slots of sphere `owner` (empty slice if out of range).
    pub fn slots(&self, owner: usize) -> &[ContactSlot<R>] {
        self.slots.get(owner).map(|s| s.as_slice()).unwrap_or(&[])
    }

    /// Index of the slot holding `partner` for `owner`, creating it (zeroed history) if new.
    ///
    /// # Errors
    /// [`Capacity::ContactsPerParticle`] when all K slots are taken.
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
        let code = partner.code();
        let row = self.slots.get_mut(owner).ok_or(CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        })?;
        let mut free = None;
        let mut found = None;
        for (s, slot) in row.iter().enumerate() {
            if slot.partner == code {
                found = Some(s);
                break;
            }
            if slot.partner == EMPTY && free.is_none() {
                free = Some(s);
            }
        }
        let s = match (found, free) {
            (Some(s), _) => s,
            (None, Some(s)) => {
                self.peak = self.peak.max(s + 1);
                if let Some(slot) = row.get_mut(s) {
                    *slot = ContactSlot {
                        partner: code,
                        history: ContactHistory::default(),
                    };
                }
                s
            }
            (None, None) => return Err(full),
        };
        match row.get_mut(s) {
            Some(slot) => Ok((s, &mut slot.history)),
            None => Err(full),
        }
    }

    /// Clear every slot of `owner` whose bit is not set in `touched` (contacts that ended).
    #[inline]
    pub fn retain(&mut self, owner: usize, touched: u32) {
        if let Some(row) = self.slots.get_mut(owner) {
            for (s, slot) in row.iter_mut().enumerate() {
                if touched & (1u32 << s) == 0 {
                    *slot = Self::EMPTY_SLOT;
                }
            }
        }
    }

    /// Clear all slots of `owner`, and every slot elsewhere naming it.
    pub fn forget(&mut self, owner: usize) {
        self.retain(owner, 0);
        let code = Partner::Sphere(owner as u32).code();
        for row in self.slots.iter_mut() {
            for slot in row.iter_mut() {
                if slot.partner == code {
                    *slot = Self::EMPTY_SLOT;
                }
            }
        }
    }

    /// Clear `owner`'s slot naming `partner`, if any.
    pub fn drop_partner(&mut self, owner: usize, partner: Partner) {
        let code = partner.code();
        if let Some(row) = self.slots.get_mut(owner) {
            for slot in row.iter_mut().filter(|s| s.partner == code) {
                *slot = Self::EMPTY_SLOT;
            }
        }
    }

    /// Overwrite a slot (used when loading a saved state).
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
        let dst = self
            .slots
            .get_mut(owner)
            .and_then(|r| r.get_mut(s))
            .ok_or(cap)?;
        *dst = slot;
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
            .slots
            .iter()
            .filter_map(|row| row.iter().rposition(|s| s.partner != EMPTY))
            .map(|s| s + 1)
            .max()
            .unwrap_or(0);
    }

    /// Apply `f` to every live slot.
    pub fn for_each_slot_mut(&mut self, mut f: impl FnMut(&mut ContactSlot<R>)) {
        for slot in self
            .slots
            .iter_mut()
            .flatten()
            .filter(|s| s.partner != EMPTY)
        {
            f(slot);
        }
    }

    /// Number of live contacts.
    pub fn live(&self) -> usize {
        self.slots
            .iter()
            .flatten()
            .filter(|s| s.partner != EMPTY)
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
        assert_eq!(t.slots(1), s.slots(1).get(..3).unwrap());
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
