//! The contact stages of one force evaluation (DESIGN §2.3), as functions over borrowed
//! storage: what a sphere touches ([`Scene::find_contacts`]), what one contact does
//! ([`Scene::resolve`]), where its force goes ([`apply`]) and what the rover and the energy
//! bookkeeping collect ([`ForceSums`]).
//!
//! The world's serial pass runs them owner by owner; the staged pass
//! ([`super::staged`]) runs each over chunks of owners, possibly on several threads. Both
//! add every term in the same order, so both give the same bits.

use crate::contact::geometry::{
    ContactGeometry, Wall, sphere_rounded_square, sphere_sphere, sphere_wall,
};
use crate::contact::rolling::pair_rolling_inertia;
use crate::contact::store::MAX_PER_OWNER;
use crate::contact::{ContactHistory, ContactOutput, Kinematics, PairLaw, Partner, resolve};
use crate::error::{Body, Capacity, CapacityError, StepError};
use crate::grains::{MassProperties, species_mass, sphere_rolling_inertia};
use crate::grid::Grid;
use crate::math::{Real, Vec2};
use crate::neighbours::NeighbourList;
use crate::rover::RoverBody;

use super::{Derived, Species};

/// One contact a sphere touches this step: the other body and the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found<R: Real> {
    /// The other body.
    pub partner: Partner,
    /// Normal, overlap, effective radius and levers.
    pub geom: ContactGeometry<R>,
}

/// The contacts of one sphere, in the canonical order ([`Scene::find_contacts`]).
pub(crate) type OwnerContacts<R> = heapless::Vec<Found<R>, MAX_PER_OWNER>;

/// What the force evaluation reads: the spheres' state (not their forces), the grid and
/// neighbour list, the rover and the derived constants.
pub(crate) struct Scene<'a, R: Real, const N: usize, const C: usize, const M: usize> {
    pub pos: &'a [Vec2<R>; N],
    pub vel: &'a [Vec2<R>; N],
    pub omega: &'a [R; N],
    pub radius: &'a [R; N],
    pub active: &'a [bool; N],
    pub species: &'a [Species; N],
    pub density: [R; 2],
    /// The world's mass table (empty for a world without one).
    pub props: &'a [MassProperties<R>; M],
    pub grid: &'a Grid<R, N, C>,
    pub neighbours: &'a NeighbourList<R, N>,
    pub rover: &'a RoverBody<R>,
    pub p: &'a Derived<R>,
}

/// The error of a contact count beyond [`MAX_PER_OWNER`].
fn owner_full() -> StepError {
    StepError::Capacity(CapacityError {
        what: Capacity::ContactsPerParticle,
        limit: MAX_PER_OWNER as u32,
    })
}

/// `j` as an index the storage's bounds checks can see below N.
#[inline]
pub(crate) fn listed<const N: usize>(j: usize) -> Result<usize, StepError> {
    if j < N {
        Ok(j)
    } else {
        Err(StepError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        }))
    }
}

/// Rank 0, 1 or 2 of a cell coordinate `c` relative to `of` (c = of − 1, of, of + 1):
/// touching spheres lie in adjacent cells; anything else is clamped.
#[inline]
fn scan_rank(c: u32, of: u32) -> u32 {
    (c + 1).saturating_sub(of).min(2)
}

/// Overlap beyond half of `radius` (the pair's effective radius; the sphere's own on the
/// rover, corners included) is a numerical failure of sphere `i` (a time step too large
/// for the impact speed), not a contact.
#[inline]
pub(crate) fn check_penetration<R: Real>(
    geom: &ContactGeometry<R>,
    radius: R,
    i: usize,
) -> Result<(), StepError> {
    if geom.overlap > R::HALF * radius {
        Err(StepError::Penetration {
            body: Body::Sphere(i as u32),
        })
    } else {
        Ok(())
    }
}

/// Admit `found` as the next contact of the list: a full list is
/// [`Capacity::ContactsPerParticle`], as the contact pool would report it.
#[inline]
fn admit<R: Real>(list: &mut OwnerContacts<R>, found: Found<R>) -> Result<(), StepError> {
    list.push(found).map_err(|_| owner_full())
}

impl<R: Real, const N: usize, const C: usize, const M: usize> Scene<'_, R, N, C, M> {
    /// Mass of sphere `i` (0 beyond the store): from the mass table if it holds `i`.
    #[inline]
    fn mass(&self, i: usize) -> R {
        if let Some(p) = self.props.get(i) {
            return p.mass;
        }
        match (self.radius.get(i), self.species.get(i)) {
            (Some(r), Some(s)) => species_mass(*r, *s, self.density),
            _ => R::ZERO,
        }
    }

    /// Rolling inertia of sphere `i` about a contact on its surface.
    #[inline]
    fn rolling_inertia(&self, i: usize) -> R {
        match self.radius.get(i) {
            Some(r) => sphere_rolling_inertia(self.mass(i), *r),
            None => R::ZERO,
        }
    }

    /// The contacts of active sphere `i` this step, into `list`, in the canonical order:
    /// its touching partners j > i from the neighbour list in the order a scan of the
    /// current cells would visit them (cells in row order around i, indices increasing,
    /// so the sums are bit for bit those of a grid scan every step), then floor, left
    /// wall, right wall, then the rover (the smooth square, or the spheres of a clump).
    ///
    /// Returns the failure that ends the list, if any: more touching spheres than
    /// [`MAX_PER_OWNER`], an overlap too deep, or more contacts than the pool lets one
    /// sphere hold. A caller that enters the contacts listed before it into the pool, in
    /// order, and then raises it, fails exactly as a pass that checked each contact just
    /// before entering it.
    pub fn find_contacts(&self, i: usize, list: &mut OwnerContacts<R>) -> Option<StepError> {
        list.clear();
        self.find_into(i, list).err()
    }

    #[allow(
        clippy::indexing_slicing,
        reason = "i and the partners are checked below N by `listed`"
    )]
    fn find_into(&self, i: usize, list: &mut OwnerContacts<R>) -> Result<(), StepError> {
        let i = listed::<N>(i)?;
        let pi = self.pos[i];
        let ri = self.radius[i];
        for &j in self.neighbours.partners(i) {
            let ju = listed::<N>(usize::from(j))?;
            let Some(geom) = sphere_sphere(&pi, ri, &self.pos[ju], self.radius[ju]) else {
                continue;
            };
            let found = Found {
                partner: Partner::Sphere(ju as u32),
                geom,
            };
            if list.push(found).is_err() {
                // More touching spheres than one may own: nothing of this sphere's is
                // entered.
                list.clear();
                return Err(owner_full());
            }
        }
        if list.len() > 1 {
            self.sort_in_scan_order(&pi, list);
        }
        for (q, f) in list.iter().enumerate() {
            if let Err(e) = check_penetration(&f.geom, f.geom.r_star, i) {
                list.truncate(q);
                return Err(e);
            }
        }
        for wall in Wall::ALL {
            let Some(geom) = sphere_wall(&pi, ri, wall, self.p.width) else {
                continue;
            };
            check_penetration(&geom, ri, i)?;
            admit(
                list,
                Found {
                    partner: Partner::Wall(wall.index()),
                    geom,
                },
            )?;
        }
        let rover = self.rover;
        if !rover.enabled {
            return Ok(());
        }
        if rover.clump.is_clump() {
            return self.find_clump_contacts(i, list);
        }
        let reach = rover.bound_radius + ri;
        let d = pi - rover.pos;
        if d.dot(&d) < reach * reach
            && let Some(geom) = sphere_rounded_square(&pi, ri, &rover.shape())
        {
            check_penetration(&geom, ri, i)?;
            admit(
                list,
                Found {
                    partner: Partner::Rover,
                    geom,
                },
            )?;
        }
        Ok(())
    }

    /// Sort the sphere contacts of a sphere at `pi` into the order a scan of the current
    /// cells would visit them: cells in row order around the sphere's, then partner index.
    fn sort_in_scan_order(&self, pi: &Vec2<R>, list: &mut OwnerContacts<R>) {
        let (cx, cy) = self.grid.coords(pi);
        let mut ranks = [0u32; MAX_PER_OWNER];
        for (f, slot) in list.iter().zip(ranks.iter_mut()) {
            if let Partner::Sphere(j) = f.partner
                && let Some(pj) = self.pos.get(j as usize)
            {
                let (jx, jy) = self.grid.coords(pj);
                *slot = ((scan_rank(jy, cy) * 3 + scan_rank(jx, cx)) << 16) | j;
            }
        }
        sort_by_rank(list, &mut ranks);
    }

    /// The contacts of sphere `i` with the spheres of a clumped rover: a sphere within
    /// reach of the centre path tests the clump spheres around its nearest path parameter
    /// ([`crate::rover::Clump::window`]), each pair a sphere–sphere contact (partner
    /// [`Partner::RoverSphere`]) with the rover's lever taken from its centre of mass.
    #[allow(clippy::indexing_slicing, reason = "i < N, checked by the caller")]
    fn find_clump_contacts(&self, i: usize, list: &mut OwnerContacts<R>) -> Result<(), StepError> {
        let i = listed::<N>(i)?;
        let pi = self.pos[i];
        let ri = self.radius[i];
        let rover = self.rover;
        let cl = rover.clump;
        let d = pi - rover.pos;
        let bound = rover.bound_radius + ri;
        if d.dot(&d) >= bound * bound {
            return Ok(());
        }
        let (c, s) = rover.rot;
        let q = Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
        let (dist_sq, inside) = cl.path_distance_sq(&q);
        if inside {
            return Err(StepError::Penetration {
                body: Body::Sphere(i as u32),
            });
        }
        let reach = cl.radius + ri;
        let out_to = cl.arc_radius + reach;
        if dist_sq >= out_to * out_to {
            return Ok(());
        }
        let n = cl.count.max(1);
        let w = cl.window(reach);
        let first = cl.nearest(&q) + n - w;
        for k in (first..=first + 2 * w).map(|k| k % n) {
            let centre = rover.clump_centre(k);
            let Some(geom) = sphere_sphere(&pi, ri, &centre, cl.radius) else {
                continue;
            };
            check_penetration(&geom, ri, i)?;
            let geom = ContactGeometry {
                lever_j: geom.lever_j + (centre - rover.pos),
                ..geom
            };
            admit(
                list,
                Found {
                    partner: Partner::RoverSphere(k as u16),
                    geom,
                },
            )?;
        }
        Ok(())
    }

    /// What contact `f` of sphere `i` needs of the law beside its geometry and history:
    /// the law of the pair's species or of the wall or rover, the pair's effective mass,
    /// its rolling inertia when the law damps rolling (else 0) and the bodies' velocities.
    #[allow(clippy::indexing_slicing, reason = "i and j are below N (`listed`)")]
    #[inline(always)]
    pub fn prepare(&self, i: usize, f: &Found<R>) -> Result<Prepared<'_, R>, StepError> {
        let i = listed::<N>(i)?;
        let species_i = self.species[i];
        let mi = self.mass(i);
        let (v_j, omega_j, law, m_star, j_inertia) = match f.partner {
            Partner::Sphere(j) => {
                let j = listed::<N>(j as usize)?;
                let mj = self.mass(j);
                let law = &self.p.sand_laws[species_i.index() + self.species[j].index()];
                let inertia = if law.rolling.is_damped() {
                    Some(self.rolling_inertia(j))
                } else {
                    None
                };
                (
                    self.vel[j],
                    self.omega[j],
                    law,
                    mi * mj / (mi + mj),
                    inertia,
                )
            }
            Partner::Wall(_) => (
                Vec2::zeros(),
                R::ZERO,
                &self.p.wall_laws[species_i.index()],
                mi,
                None,
            ),
            Partner::Rover | Partner::RoverSphere(_) => {
                let rover = self.rover;
                let law = if species_i == Species::Coarse {
                    &rover.coarse_sand_law
                } else {
                    &rover.sand_law
                };
                let inertia = if law.rolling.is_damped() {
                    Some(rover.rolling_inertia(&f.geom.lever_j))
                } else {
                    None
                };
                (
                    rover.vel,
                    rover.omega,
                    law,
                    mi * rover.mass / (mi + rover.mass),
                    inertia,
                )
            }
        };
        let rolling_inertia = if law.rolling.is_damped() {
            pair_rolling_inertia(self.rolling_inertia(i), j_inertia)
        } else {
            R::ZERO
        };
        Ok(Prepared {
            law,
            m_star,
            rolling_inertia,
            kin: Kinematics {
                v_i: self.vel[i],
                omega_i: self.omega[i],
                v_j,
                omega_j,
            },
        })
    }

    /// Resolve contact `f` of sphere `i` for this step with its history `hist`
    /// ([`Self::prepare`], then the law).
    #[inline]
    pub fn resolve(
        &self,
        i: usize,
        f: &Found<R>,
        hist: &mut ContactHistory<R>,
    ) -> Result<ContactOutput<R>, StepError> {
        let p = self.prepare(i, f)?;
        Ok(resolve(
            &f.geom,
            p.m_star,
            p.rolling_inertia,
            &p.kin,
            p.law,
            hist,
            self.p.dt,
        ))
    }

    /// The step's length Δt.
    #[inline]
    pub fn dt(&self) -> R {
        self.p.dt
    }
}

/// A contact's arguments of the law beside its geometry and history
/// ([`Scene::prepare`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared<'a, R: Real> {
    /// The pair's constants.
    pub law: &'a PairLaw<R>,
    /// Effective mass m*.
    pub m_star: R,
    /// The pair's rolling inertia (0 unless the law damps rolling).
    pub rolling_inertia: R,
    /// The bodies' velocities.
    pub kin: Kinematics<R>,
}

/// Sort the list by rank (insertion sort: a handful, nearly always in order).
#[inline]
fn sort_by_rank<R: Real>(list: &mut OwnerContacts<R>, ranks: &mut [u32; MAX_PER_OWNER]) {
    for k in 1..list.len() {
        let mut m = k;
        while m > 0 {
            let (Some(a), Some(b)) = (ranks.get(m - 1), ranks.get(m)) else {
                break;
            };
            if a <= b {
                break;
            }
            ranks.swap(m - 1, m);
            if let Some([x, y]) = list.get_mut(m - 1..=m) {
                core::mem::swap(x, y);
            }
            m -= 1;
        }
    }
}

/// Add contact `out` of sphere `i` with `partner` to the spheres' forces and torques: i
/// gets the force and its torque, a partner sphere the opposite force and its torque.
/// Only the spheres in `lo..lo + force.len()` are written (a staged pass gives each chunk
/// its own).
#[inline]
pub(crate) fn apply<R: Real>(
    force: &mut [Vec2<R>],
    torque: &mut [R],
    lo: usize,
    i: usize,
    partner: Partner,
    out: &ContactOutput<R>,
) {
    if let Some(k) = i.checked_sub(lo) {
        if let Some(f) = force.get_mut(k) {
            *f += out.force_on_i;
        }
        if let Some(t) = torque.get_mut(k) {
            *t += out.torque_on_i;
        }
    }
    if let Partner::Sphere(j) = partner {
        apply_to_partner(force, torque, lo, j as usize, out);
    }
}

/// The partner sphere `j`'s share of a contact (if `j` is among the spheres written).
#[inline]
pub(crate) fn apply_to_partner<R: Real>(
    force: &mut [Vec2<R>],
    torque: &mut [R],
    lo: usize,
    j: usize,
    out: &ContactOutput<R>,
) {
    if let Some(k) = j.checked_sub(lo) {
        if let Some(f) = force.get_mut(k) {
            *f -= out.force_on_i;
        }
        if let Some(t) = torque.get_mut(k) {
            *t += out.torque_on_j;
        }
    }
}

/// What the contacts of one evaluation add up to beyond the spheres: the elastic energy
/// and the rover's force, torque and contact count, summed in the canonical order (the
/// contacts of a clumped rover's spheres summed per sphere first, then added).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ForceSums<R: Real> {
    pub elastic: R,
    pub rover_force: Vec2<R>,
    pub rover_torque: R,
    pub rover_contacts: u32,
    clump_force: Vec2<R>,
    clump_torque: R,
    clump_elastic: R,
    clump_contacts: u32,
}

impl<R: Real> ForceSums<R> {
    pub fn new() -> Self {
        ForceSums {
            elastic: R::ZERO,
            rover_force: Vec2::zeros(),
            rover_torque: R::ZERO,
            rover_contacts: 0,
            clump_force: Vec2::zeros(),
            clump_torque: R::ZERO,
            clump_elastic: R::ZERO,
            clump_contacts: 0,
        }
    }

    /// Count contact `out` with `partner`.
    #[inline]
    pub fn add(&mut self, partner: Partner, out: &ContactOutput<R>) {
        match partner {
            Partner::Sphere(_) | Partner::Wall(_) => self.elastic += out.elastic_energy,
            Partner::Rover => {
                self.elastic += out.elastic_energy;
                self.rover_force -= out.force_on_i;
                self.rover_torque += out.torque_on_j;
                self.rover_contacts += 1;
            }
            Partner::RoverSphere(_) => {
                self.clump_elastic += out.elastic_energy;
                self.clump_force -= out.force_on_i;
                self.clump_torque += out.torque_on_j;
                self.clump_contacts += 1;
            }
        }
    }

    /// Close the contacts of one sphere: its contacts with a clumped rover's spheres join
    /// the totals. (A sphere without any adds nothing: none of these sums can be −0, so
    /// adding +0 would not change a bit.)
    #[inline]
    pub fn end_owner(&mut self) {
        if self.clump_contacts > 0 {
            self.rover_force += self.clump_force;
            self.rover_torque += self.clump_torque;
            self.rover_contacts += self.clump_contacts;
            self.elastic += self.clump_elastic;
            self.clump_force = Vec2::zeros();
            self.clump_torque = R::ZERO;
            self.clump_elastic = R::ZERO;
            self.clump_contacts = 0;
        }
    }
}
