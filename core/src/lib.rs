//! # hop-core
//!
//! A `no_std`, allocation-free discrete-element (DEM) engine for a hopping asteroid
//! rover, with the rover model, hop detection, lookup tables and the onboard planner.
//!
//! Conventions, stated once: SI units everywhere; plane simulation in x (horizontal)
//! and y (up), rotation about z (counter-clockwise positive); for a contact between
//! bodies i and j the unit normal n points from j to i and the overlap δ is positive
//! while they touch.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// bytemuck's Zeroable derive repeats the struct's `R: Real` bound in a where-clause.
#![allow(clippy::multiple_bound_locations)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

pub mod math;
pub mod onboard;
pub mod planner;
pub mod range;
pub mod table;

pub use math::{Real, Vec2};
pub mod contact;
pub mod error;
pub mod grains;
pub mod grid;
pub mod material;
pub mod neighbours;
pub mod world;

pub use error::{Body, Capacity, CapacityError, ParamError, SetupError, StepError, SweepError};
pub use material::Material;
pub use range::{Range, RangeError};
pub use world::{World, WorldConfig};
pub mod bed;
pub mod hop;
pub mod rover;
