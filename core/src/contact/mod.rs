//! The contact law of DESIGN §2.2 and its parts, one job per module:
//!
//! * [`geometry`]: one pure function per pair of shapes (sphere–sphere, sphere–wall,
//!   corner–wall, sphere–rover) giving a [`ContactGeometry`];
//! * [`normal`], [`tangential`], [`rolling`]: the sub-laws, each with its parameters and
//!   (tangential, rolling) its per-contact state;
//! * [`mix`]: the mixing rule, the [`PairLaw`] a pair of materials uses;
//! * [`damping`]: restitution e → damping ratio β;
//! * [`law`]: [`resolve`], the sub-laws chained for one contact, and the per-contact
//!   [`ContactHistory`];
//! * [`batch`]: the same law over a batch of contacts in structure-of-arrays form
//!   ([`LawBatch`]), lane for lane the bits of [`resolve`];
//! * [`store`]: the histories of a world's contacts in fixed memory.

pub mod batch;
pub mod damping;
pub mod geometry;
pub mod law;
pub mod mix;
pub mod normal;
pub mod rolling;
pub mod store;
pub mod tangential;

pub use batch::{LANES_F32, LANES_F64, LawBatch};
pub use geometry::{ContactGeometry, Wall};
pub use law::{ContactHistory, ContactOutput, Kinematics, resolve};
pub use mix::PairLaw;
pub use store::{ContactEntry, MAX_SPHERES, Partner, entry_bytes};
