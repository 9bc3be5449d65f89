//! The contact law of DESIGN §2.2, one sub-law per module, and per-contact history.
//!
//! [`law::resolve`] computes the relative kinematics once, then the Hertz normal force
//! ([`normal`]), the Mindlin tangential force with its Coulomb cap ([`tangential`]) and
//! the EPSD rolling moment ([`rolling`]), updating the contact's [`ContactHistory`].

pub mod damping;
pub mod law;
pub mod normal;
pub mod rolling;
pub mod store;
pub mod tangential;

pub use law::{ContactGeometry, ContactOutput, Kinematics, resolve};
pub use store::{ContactHistory, ContactSlot, MAX_SPHERES, Partner, slot_bytes};
