//! The spheres' halves of velocity Verlet (DESIGN §2.3) over a run of spheres: the first
//! kick and the drift (with the retirement of ejecta and the weights that start the next
//! force evaluation), and the second kick with the blow-up checks. Each sphere's update
//! reads only its own state, so a run may be split anywhere and the pieces done at once.

use crate::error::{Body, StepError};
use crate::grains::{Grains, MassProperties};
use crate::math::{Real, Vec2};

use super::Species;

/// The spheres `lo..lo + len` of a world's storage, for one half kick.
pub(crate) struct SphereRun<'a, R: Real> {
    pub lo: usize,
    pub pos: &'a mut [Vec2<R>],
    pub vel: &'a mut [Vec2<R>],
    pub omega: &'a mut [R],
    pub force: &'a mut [Vec2<R>],
    pub torque: &'a mut [R],
    pub active: &'a mut [bool],
    pub radius: &'a [R],
    pub species: &'a [Species],
    pub density: [R; 2],
    /// The run's part of the world's mass table (shorter than the run, or empty, when the
    /// table is).
    pub props: &'a [MassProperties<R>],
}

/// What a first half kick and drift of a run found: spheres retired, and the largest
/// squared speed after the kick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Drift<R> {
    pub ejected: u32,
    pub max_speed_sq: R,
}

impl<'a, R: Real> SphereRun<'a, R> {
    /// The first `n` spheres of `g`, with the mass table `props`.
    pub fn of<const N: usize>(
        g: &'a mut Grains<R, N>,
        props: &'a [MassProperties<R>],
        n: usize,
    ) -> Self {
        let n = n.min(N);
        SphereRun {
            lo: 0,
            pos: g.pos.get_mut(..n).unwrap_or(&mut []),
            vel: g.vel.get_mut(..n).unwrap_or(&mut []),
            omega: g.omega.get_mut(..n).unwrap_or(&mut []),
            force: g.force.get_mut(..n).unwrap_or(&mut []),
            torque: g.torque.get_mut(..n).unwrap_or(&mut []),
            active: g.active.get_mut(..n).unwrap_or(&mut []),
            radius: g.radius.get(..n).unwrap_or(&[]),
            species: g.species.get(..n).unwrap_or(&[]),
            density: g.density,
            props: props.get(..n).unwrap_or(props),
        }
    }

    /// Split after `k` spheres (all of them if there are fewer).
    pub fn split(self, k: usize) -> (Self, Self) {
        let k = k.min(self.pos.len());
        let (pos, pos_b) = self.pos.split_at_mut(k.min(self.pos.len()));
        let (vel, vel_b) = self.vel.split_at_mut(k.min(self.vel.len()));
        let (omega, omega_b) = self.omega.split_at_mut(k.min(self.omega.len()));
        let (force, force_b) = self.force.split_at_mut(k.min(self.force.len()));
        let (torque, torque_b) = self.torque.split_at_mut(k.min(self.torque.len()));
        let (active, active_b) = self.active.split_at_mut(k.min(self.active.len()));
        let (radius, radius_b) = self.radius.split_at(k.min(self.radius.len()));
        let (species, species_b) = self.species.split_at(k.min(self.species.len()));
        let (props, props_b) = self.props.split_at(k.min(self.props.len()));
        (
            SphereRun {
                lo: self.lo,
                pos,
                vel,
                omega,
                force,
                torque,
                active,
                radius,
                species,
                density: self.density,
                props,
            },
            SphereRun {
                lo: self.lo + k,
                pos: pos_b,
                vel: vel_b,
                omega: omega_b,
                force: force_b,
                torque: torque_b,
                active: active_b,
                radius: radius_b,
                species: species_b,
                density: self.density,
                props: props_b,
            },
        )
    }

    /// v += a Δt/2 and x += v Δt for the active spheres, retiring those whose bottom is
    /// above `height`; every sphere's force starts again from its weight m·(0, −g) and
    /// its torque from zero. `STORED`: the masses come from the run's mass table when it
    /// covers the run (else, and without `STORED`, they are computed: the same bits).
    pub fn kick_drift<const STORED: bool>(&mut self, dt: R, gravity: R, height: R) -> Drift<R> {
        let props = self.props;
        if STORED && props.len() == self.radius.len() {
            self.kick_drift_with(dt, gravity, height, props.iter().map(Some))
        } else {
            self.kick_drift_with(dt, gravity, height, core::iter::repeat(None))
        }
    }

    /// [`Self::kick_drift`] with each sphere's mass properties from `stored`, in run order
    /// (`None`: computed from the sphere's radius and species).
    #[inline(always)]
    fn kick_drift_with(
        &mut self,
        dt: R,
        gravity: R,
        height: R,
        stored: impl Iterator<Item = Option<&'a MassProperties<R>>>,
    ) -> Drift<R> {
        let h = R::HALF * dt;
        let weight = Vec2::new(R::ZERO, -gravity);
        let mut ejected = 0;
        let mut max_speed_sq = R::ZERO;
        for ((((((pos, vel), omega), force), torque), active), ((r, s), stored)) in self
            .pos
            .iter_mut()
            .zip(self.vel.iter_mut())
            .zip(self.omega.iter_mut())
            .zip(self.force.iter_mut())
            .zip(self.torque.iter_mut())
            .zip(self.active.iter_mut())
            .zip(self.radius.iter().zip(self.species).zip(stored))
        {
            let m = stored.map_or_else(|| MassProperties::of(*r, *s, self.density), |p| *p);
            if *active {
                *vel += *force * (m.inv_mass * h);
                *omega += *torque * m.inv_inertia * h;
                let v = *vel;
                max_speed_sq = max_speed_sq.max(v.dot(&v));
                *pos += v * dt;
                if pos.y - *r > height {
                    *active = false;
                    ejected += 1;
                }
            }
            *force = weight * m.mass;
            *torque = R::ZERO;
        }
        Drift {
            ejected,
            max_speed_sq,
        }
    }

    /// v += a Δt/2 with the new forces for the active spheres, each checked right after
    /// its kick: a non-finite state, a speed² above `max_speed_sq`, a sphere through the
    /// floor or a side wall of a box of `width` stop the run at that sphere. `STORED` as
    /// for [`Self::kick_drift`].
    pub fn kick_and_check<const STORED: bool>(
        &mut self,
        dt: R,
        max_speed_sq: R,
        width: R,
    ) -> Result<(), StepError> {
        let props = self.props;
        if STORED && props.len() == self.radius.len() {
            self.kick_and_check_with(dt, max_speed_sq, width, props.iter().map(Some))
        } else {
            self.kick_and_check_with(dt, max_speed_sq, width, core::iter::repeat(None))
        }
    }

    /// [`Self::kick_and_check`] with the masses of `stored`, as [`Self::kick_drift_with`].
    #[inline(always)]
    fn kick_and_check_with(
        &mut self,
        dt: R,
        max_speed_sq: R,
        width: R,
        stored: impl Iterator<Item = Option<&'a MassProperties<R>>>,
    ) -> Result<(), StepError> {
        let h = R::HALF * dt;
        for (k, ((((pos, vel), omega), (force, torque)), (active, ((r, s), stored)))) in self
            .pos
            .iter()
            .zip(self.vel.iter_mut())
            .zip(self.omega.iter_mut())
            .zip(self.force.iter().zip(self.torque.iter()))
            .zip(
                self.active
                    .iter()
                    .zip(self.radius.iter().zip(self.species).zip(stored)),
            )
            .enumerate()
        {
            if !*active {
                continue;
            }
            let m = stored.map_or_else(|| MassProperties::of(*r, *s, self.density), |p| *p);
            *vel += *force * (m.inv_mass * h);
            *omega += *torque * m.inv_inertia * h;
            let (p, v, w) = (*pos, *vel, *omega);
            let body = Body::Sphere((self.lo + k) as u32);
            if !(p.x.is_finite()
                && p.y.is_finite()
                && v.x.is_finite()
                && v.y.is_finite()
                && w.is_finite())
            {
                return Err(StepError::NonFinite { body });
            }
            if v.dot(&v) > max_speed_sq {
                return Err(StepError::Runaway { body });
            }
            if p.y < -*r || p.x < -*r || p.x > width + *r {
                return Err(StepError::Penetration { body });
            }
        }
        Ok(())
    }
}
