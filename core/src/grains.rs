//! Sphere storage: structure of arrays with a const-generic capacity N.
//!
//! Spheres move in the x–y plane and rotate about z; masses and inertias are those of
//! spheres (m = 4/3 π r³ ρ, I = 2/5 m r²).

use crate::error::{Capacity, CapacityError};
use crate::math::{Real, Vec2};
use crate::world::Species;
use crate::world::WorldParamError;

/// The spheres of a bed.
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct Grains<R: Real, const N: usize> {
    /// Number of stored spheres (active or retired); indices `0..count` are in use.
    pub count: u32,
    /// Centre positions (m).
    pub pos: [Vec2<R>; N],
    /// Velocities (m/s).
    pub vel: [Vec2<R>; N],
    /// Angular velocities about z (rad/s).
    pub omega: [R; N],
    /// Forces of the last evaluation (N).
    pub force: [Vec2<R>; N],
    /// Torques of the last evaluation (N m).
    pub torque: [R; N],
    /// Radii (m).
    pub radius: [R; N],
    /// Density of each species (kg/m³; index [`Self::species`]), set by the world when it
    /// is configured. A sphere's mass, 1 / mass and moment of inertia are computed from its
    /// radius and this ([`Self::mass`], [`Self::inverse_mass`], [`Self::inverse_inertia`])
    /// with the same operations as a stored mass would take, so the same bits, in 4 fewer
    /// bytes per sphere.
    pub density: [R; 2],
    /// False once a sphere has left the domain (ejecta) and is retired.
    pub active: [bool; N],
    /// Species of each sphere.
    pub species: [Species; N],
}

impl<R: Real, const N: usize> Grains<R, N> {
    /// Empty storage.
    pub const fn new() -> Self {
        let z = Vec2::new(R::ZERO, R::ZERO);
        Grains {
            count: 0,
            pos: [z; N],
            vel: [z; N],
            omega: [R::ZERO; N],
            force: [z; N],
            torque: [R::ZERO; N],
            radius: [R::ZERO; N],
            density: [R::ZERO; 2],
            active: [false; N],
            species: [Species::Fine; N],
        }
    }

    /// Number of spheres in use.
    #[inline]
    pub fn len(&self) -> usize {
        (self.count as usize).min(N)
    }

    /// True when no sphere is stored.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Remove every sphere.
    pub fn clear(&mut self) {
        self.count = 0;
    }

    /// Add a sphere of `radius` and `species` at rest at `pos`; returns its index. Its
    /// density is the species' in [`Self::density`].
    ///
    /// # Errors
    /// [`Capacity::Particles`] when N spheres are stored already.
    pub fn push(
        &mut self,
        pos: Vec2<R>,
        radius: R,
        species: Species,
    ) -> Result<u32, CapacityError> {
        let i = self.len();
        if i >= N || i >= u32::MAX as usize - 16 {
            return Err(CapacityError {
                what: Capacity::Particles,
                limit: N as u32,
            });
        }
        #[allow(clippy::indexing_slicing, reason = "i < N checked above")]
        {
            self.pos[i] = pos;
            self.vel[i] = Vec2::zeros();
            self.omega[i] = R::ZERO;
            self.force[i] = Vec2::zeros();
            self.torque[i] = R::ZERO;
            self.radius[i] = radius;
            self.active[i] = true;
            self.species[i] = species;
        }
        self.count += 1;
        Ok(i as u32)
    }

    /// Mass of sphere `i`, 4/3 π r³ ρ of its radius and species (0 for an index beyond the
    /// store).
    #[inline]
    pub fn mass(&self, i: usize) -> R {
        match (self.radius.get(i), self.species.get(i)) {
            (Some(r), Some(s)) => species_mass(*r, *s, self.density),
            _ => R::ZERO,
        }
    }

    /// 1 / mass of sphere `i` (0 for an index beyond the store).
    #[inline]
    pub fn inverse_mass(&self, i: usize) -> R {
        self.inverse_mass_and_inertia(i).0
    }

    /// 1 / moment of inertia of sphere `i` about its centre (solid sphere, 2/5 m r²; 0 for
    /// an index beyond the store).
    #[inline]
    pub fn inverse_inertia(&self, i: usize) -> R {
        self.inverse_mass_and_inertia(i).1
    }

    /// (1 / mass, 1 / moment of inertia) of sphere `i`, from one computation of its mass
    /// (the integrator's kicks need both); (0, 0) for an index beyond the store.
    #[inline]
    pub fn inverse_mass_and_inertia(&self, i: usize) -> (R, R) {
        let (_, inv_mass, inv_inertia) = self.mass_properties(i);
        (inv_mass, inv_inertia)
    }

    /// (mass, 1 / mass, 1 / moment of inertia) of sphere `i`, from one computation of its
    /// mass; zeros for an index beyond the store.
    #[inline]
    pub fn mass_properties(&self, i: usize) -> (R, R, R) {
        match (self.radius.get(i), self.species.get(i)) {
            (Some(r), Some(s)) if i < self.len() => sphere_mass_properties(*r, *s, self.density),
            _ => (R::ZERO, R::ZERO, R::ZERO),
        }
    }

    /// Rolling inertia of sphere `i` about a contact on its surface, I + m r² = 7/5 m r²
    /// ([`crate::contact::rolling::body_rolling_inertia`]; 0 beyond the store).
    #[inline]
    pub fn rolling_inertia(&self, i: usize) -> R {
        match self.radius.get(i) {
            Some(r) => sphere_rolling_inertia(self.mass(i), *r),
            None => R::ZERO,
        }
    }

    /// Number of active (not retired) spheres.
    pub fn active_count(&self) -> usize {
        self.active.iter().take(self.len()).filter(|a| **a).count()
    }

    /// Translational plus rotational kinetic energy of the active spheres (J).
    pub fn kinetic_energy(&self) -> R {
        let n = self.len();
        let mut e = R::ZERO;
        for (i, (((v, w), r), a)) in self
            .vel
            .iter()
            .zip(&self.omega)
            .zip(&self.radius)
            .zip(&self.active)
            .take(n)
            .enumerate()
        {
            if *a {
                let m = self.mass(i);
                // ω² / (1 / I), as when 1 / I was stored: the same bits.
                let inv_inertia = R::ONE / moment_of_inertia(m, *r);
                e += R::HALF * (m * v.dot(v) + *w * *w / inv_inertia);
            }
        }
        e
    }
}

impl<R: Real, const N: usize> Default for Grains<R, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// Mass of a sphere of `radius` and `density`, 4/3 π r³ ρ (the one expression, so every
/// use gives the same bits).
/// Mass of a sphere of `radius` and `species`, the species' densities `density` (fine,
/// coarse).
#[inline]
pub(crate) fn species_mass<R: Real>(radius: R, species: Species, density: [R; 2]) -> R {
    let [fine, coarse] = density;
    let rho = match species {
        Species::Fine => fine,
        Species::Coarse => coarse,
    };
    sphere_mass(radius, rho)
}

/// m, 1/m and 1/I of a sphere of `radius` and `species`.
#[inline]
pub(crate) fn sphere_mass_properties<R: Real>(
    radius: R,
    species: Species,
    density: [R; 2],
) -> (R, R, R) {
    let m = species_mass(radius, species, density);
    (m, R::ONE / m, R::ONE / moment_of_inertia(m, radius))
}

/// A sphere's mass, 1 / mass and 1 / moment of inertia, as a world with a mass table
/// stores them ([`crate::world::World`]'s `M`): the values of
/// [`Grains::mass_properties`], bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub struct MassProperties<R: Real> {
    /// m (kg).
    pub mass: R,
    /// 1 / m.
    pub inv_mass: R,
    /// 1 / I about the centre.
    pub inv_inertia: R,
}

impl<R: Real> MassProperties<R> {
    /// All zero (an unused entry).
    pub const ZERO: Self = MassProperties {
        mass: R::ZERO,
        inv_mass: R::ZERO,
        inv_inertia: R::ZERO,
    };

    /// The properties of a sphere of `radius` and `species` ([`sphere_mass_properties`]).
    #[inline]
    pub(crate) fn of(radius: R, species: Species, density: [R; 2]) -> Self {
        let (mass, inv_mass, inv_inertia) = sphere_mass_properties(radius, species, density);
        MassProperties {
            mass,
            inv_mass,
            inv_inertia,
        }
    }
}

/// Rolling inertia of a sphere of `mass` and `radius` about a contact on its surface,
/// I + m r² ([`crate::contact::rolling::body_rolling_inertia`]).
#[inline]
pub(crate) fn sphere_rolling_inertia<R: Real>(mass: R, radius: R) -> R {
    crate::contact::rolling::body_rolling_inertia(moment_of_inertia(mass, radius), mass, radius)
}

#[inline]
fn sphere_mass<R: Real>(radius: R, density: R) -> R {
    R::FOUR_THIRDS * R::PI * radius * radius * radius * density
}

/// Moment of inertia of a solid sphere of `mass` and `radius` about its centre, 2/5 m r².
#[inline]
pub(crate) fn moment_of_inertia<R: Real>(mass: R, radius: R) -> R {
    R::TWO_FIFTHS * mass * radius * radius
}

/// Validate a radius.
pub(crate) fn check_radius<R: Real>(r: R) -> Result<(), WorldParamError> {
    if r.is_finite() && r > R::ZERO {
        Ok(())
    } else {
        Err(WorldParamError::Radius)
    }
}
