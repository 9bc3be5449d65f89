//! The saved form of a settled bed: postcard records, no allocator.
//!
//! A header (magic `HOPB`, format version, precision, counts, gravity and the world's
//! configuration), then one record per sphere followed by its live contacts. Three
//! versions, each the smallest that holds the bed, so a bed of the seed's law saves the
//! same bytes it always did:
//!
//! * 1 — a uniform bed of the seed's contact law;
//! * 2 — a graded bed: as 1, with the coarse-grain factor as an f64 record after the
//!   header;
//! * 3 — any other contact law ([`LawChoice`] not the seed's for sand or walls): the
//!   coarse-grain factor (1 for a uniform bed), then a record of the sand's and the
//!   walls' law choices.

use super::BedError;
use crate::contact::damping::DampingModel;
use crate::contact::rolling::RollingState;
use crate::contact::tangential::TangentialState;
use crate::contact::{ContactEntry, ContactHistory, Partner};
use crate::material::{LawChoice, Material};
use crate::math::{Real, Vec2, lit};
use crate::world::{TimeStep, World, WorldConfig};

const MAGIC: [u8; 4] = *b"HOPB";
/// Version of the saved-bed byte format of a uniform bed.
pub const BED_FORMAT_VERSION: u16 = 1;
/// Version of a graded bed's saved form: as version 1, with the coarse-grain factor as an
/// f64 record right after the header.
pub const GRADED_BED_FORMAT_VERSION: u16 = 2;
/// Version of a bed of another contact law than the seed's (module docs).
pub const LAW_BED_FORMAT_VERSION: u16 = 3;

/// A material as the header stores it: the elastic and frictional constants (the law
/// choices, when not the seed's, are the version-3 [`LawRecord`]).
#[derive(serde::Serialize, serde::Deserialize)]
struct MaterialRecord {
    young: f64,
    poisson: f64,
    density: f64,
    restitution: f64,
    friction: f64,
    rolling_friction: f64,
}

impl MaterialRecord {
    fn of(m: &Material) -> Self {
        MaterialRecord {
            young: m.young,
            poisson: m.poisson,
            density: m.density,
            restitution: m.restitution,
            friction: m.friction,
            rolling_friction: m.rolling_friction,
        }
    }

    fn material(&self, law: LawChoice) -> Material {
        Material {
            young: self.young,
            poisson: self.poisson,
            density: self.density,
            restitution: self.restitution,
            friction: self.friction,
            rolling_friction: self.rolling_friction,
            rolling_damping: law.rolling_damping,
            tangential: law.tangential,
        }
    }
}

/// The world's configuration as the header stores it (the coarse-grain factor and the
/// law choices are records of their own).
#[derive(serde::Serialize, serde::Deserialize)]
struct ConfigRecord {
    sand: MaterialRecord,
    wall: MaterialRecord,
    damping: DampingModel,
    width: f64,
    height: f64,
    gravity: f64,
    min_radius: f64,
    max_radius: f64,
    time_step: TimeStep,
    max_speed: f64,
}

impl ConfigRecord {
    fn of(c: &WorldConfig) -> Self {
        ConfigRecord {
            sand: MaterialRecord::of(&c.sand),
            wall: MaterialRecord::of(&c.wall),
            damping: c.damping,
            width: c.width,
            height: c.height,
            gravity: c.gravity,
            min_radius: c.min_radius,
            max_radius: c.max_radius,
            time_step: c.time_step,
            max_speed: c.max_speed,
        }
    }

    fn config(&self, coarse_grain: f64, law: &LawRecord) -> WorldConfig {
        WorldConfig {
            sand: self.sand.material(law.sand),
            wall: self.wall.material(law.wall),
            damping: self.damping,
            width: self.width,
            height: self.height,
            gravity: self.gravity,
            min_radius: self.min_radius,
            max_radius: self.max_radius,
            time_step: self.time_step,
            max_speed: self.max_speed,
            coarse_grain,
        }
    }
}

/// The law choices of a version-3 bed.
#[derive(serde::Serialize, serde::Deserialize)]
struct LawRecord {
    sand: LawChoice,
    wall: LawChoice,
}

impl LawRecord {
    const SEED: Self = LawRecord {
        sand: LawChoice::SEED,
        wall: LawChoice::SEED,
    };
}

#[derive(serde::Serialize, serde::Deserialize)]
struct BedHeader {
    magic: [u8; 4],
    version: u16,
    precision: u8,
    count: u32,
    step: u64,
    ejected: u32,
    gravity: f64,
    config: ConfigRecord,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
struct SphereRecord<R: Real> {
    pos: [R; 2],
    vel: [R; 2],
    /// A sphere's rotation angle, which no force depends on and the world no longer
    /// stores (since 2026-12-13): written as 0, ignored on load. Kept so that beds saved
    /// before load unchanged.
    angle: R,
    omega: R,
    force: [R; 2],
    torque: R,
    radius: R,
    active: bool,
    contacts: u8,
}

/// A live contact: its place among the sphere's, its partner and its history.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
struct ContactRecord<R: Real> {
    slot: u8,
    partner: u32,
    spring: R,
    moment: R,
}

fn put<T: serde::Serialize>(value: &T, buf: &mut [u8], at: &mut usize) -> Result<(), BedError> {
    let rest = buf.get_mut(*at..).ok_or(BedError::BufferTooSmall)?;
    let used = postcard::to_slice(value, rest)
        .map_err(|_| BedError::BufferTooSmall)?
        .len();
    *at += used;
    Ok(())
}

fn take<'a, T: serde::Deserialize<'a>>(bytes: &mut &'a [u8]) -> Result<T, BedError> {
    let (v, rest) = postcard::take_from_bytes(bytes).map_err(|_| BedError::Decode)?;
    *bytes = rest;
    Ok(v)
}

/// Save the full state of `world` (configuration, spheres, contact histories) into `buf`.
/// Returns the number of bytes written. Loading it back with [`load`] gives a world that
/// continues bit-identically.
///
/// # Errors
/// [`BedError::BufferTooSmall`].
pub fn save<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    config: &WorldConfig,
    buf: &mut [u8],
) -> Result<usize, BedError> {
    let g = &world.grains();
    let mut at = 0;
    let law = LawRecord {
        sand: config.sand.law(),
        wall: config.wall.law(),
    };
    let seed_law = law.sand.is_seed() && law.wall.is_seed();
    let version = if !seed_law {
        LAW_BED_FORMAT_VERSION
    } else if config.is_graded() {
        GRADED_BED_FORMAT_VERSION
    } else {
        BED_FORMAT_VERSION
    };
    let header = BedHeader {
        magic: MAGIC,
        version,
        precision: core::mem::size_of::<R>() as u8,
        count: g.len() as u32,
        step: world.steps(),
        ejected: world.ejected(),
        gravity: world.gravity().to_f64(),
        config: ConfigRecord::of(config),
    };
    put(&header, buf, &mut at)?;
    if version != BED_FORMAT_VERSION {
        put(&config.coarse_grain, buf, &mut at)?;
    }
    if version == LAW_BED_FORMAT_VERSION {
        put(&law, buf, &mut at)?;
    }
    for i in 0..g.len() {
        let live = world.contacts_of(i).count() as u8;
        if let (Some(p), Some(v), Some(w), Some(f), Some(t), Some(r), Some(act)) = (
            g.pos.get(i),
            g.vel.get(i),
            g.omega.get(i),
            g.force.get(i),
            g.torque.get(i),
            g.radius.get(i),
            g.active.get(i),
        ) {
            let rec = SphereRecord {
                pos: [p.x, p.y],
                vel: [v.x, v.y],
                angle: R::ZERO,
                omega: *w,
                force: [f.x, f.y],
                torque: *t,
                radius: *r,
                active: *act,
                contacts: live,
            };
            put(&rec, buf, &mut at)?;
        }
        for (s, slot) in world.contacts_of(i).enumerate() {
            if slot.partner == 0 {
                continue;
            }
            let rec = ContactRecord {
                slot: s as u8,
                partner: slot.partner,
                spring: slot.history.tangential.spring,
                moment: slot.history.rolling.moment,
            };
            put(&rec, buf, &mut at)?;
        }
    }
    Ok(at)
}

/// Load a state saved by [`save`] into `world`; returns the configuration it was made with.
///
/// # Errors
/// [`BedError::Decode`] for bytes that are not a valid saved bed of this precision, or a
/// set-up error if it does not fit the capacities.
pub fn load<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    bytes: &[u8],
) -> Result<WorldConfig, BedError> {
    load_converted::<R, R, N, K, C, M>(world, bytes)
}

/// Load a state saved by [`save`] from a world of precision `S` into `world` of precision
/// `R`, rounding every number to `R` (exact when `S` = `R`: this is [`load`]). A bed
/// settled in f64 on the ground becomes the f32 bed a firmware loads; the cast moves each
/// sphere by at most half an f32 unit (≈ 4 nm at 5 cm), far below the contacts' overlaps.
///
/// # Errors
/// As [`load`]; [`BedError::Decode`] also when the bytes are not of precision `S`, or when
/// a sphere's contacts need more pool entries than `world` has.
pub fn load_converted<
    S: Real,
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    world: &mut World<R, N, K, C, M>,
    bytes: &[u8],
) -> Result<WorldConfig, BedError> {
    let cast = |x: S| -> R { lit(x.to_f64()) };
    let mut rest = bytes;
    let h: BedHeader = take(&mut rest)?;
    if h.magic != MAGIC || h.precision as usize != core::mem::size_of::<S>() {
        return Err(BedError::Decode);
    }
    let config = match h.version {
        BED_FORMAT_VERSION => h.config.config(1.0, &LawRecord::SEED),
        GRADED_BED_FORMAT_VERSION => {
            let c = h.config.config(take(&mut rest)?, &LawRecord::SEED);
            if !c.is_graded() {
                return Err(BedError::Decode);
            }
            c
        }
        LAW_BED_FORMAT_VERSION => {
            let coarse_grain = take(&mut rest)?;
            let law: LawRecord = take(&mut rest)?;
            if law.sand.is_seed() && law.wall.is_seed() {
                return Err(BedError::Decode);
            }
            h.config.config(coarse_grain, &law)
        }
        _ => return Err(BedError::Decode),
    };
    super::lattice::fits_capacity::<N>(h.count as usize)?;
    world.configure(&config)?;
    world.set_gravity(lit(h.gravity))?;
    for i in 0..h.count as usize {
        let rec: SphereRecord<S> = take(&mut rest)?;
        let idx = world
            .add_sphere(
                Vec2::new(cast(rec.pos[0]), cast(rec.pos[1])),
                cast(rec.radius),
            )
            .map_err(|_| BedError::Decode)? as usize;
        let g = world.grains_mut();
        if let (Some(v), Some(w), Some(f), Some(t), Some(act)) = (
            g.vel.get_mut(idx),
            g.omega.get_mut(idx),
            g.force.get_mut(idx),
            g.torque.get_mut(idx),
            g.active.get_mut(idx),
        ) {
            *v = Vec2::new(cast(rec.vel[0]), cast(rec.vel[1]));
            *w = cast(rec.omega);
            *f = Vec2::new(cast(rec.force[0]), cast(rec.force[1]));
            *t = cast(rec.torque);
            *act = rec.active;
        }
        for _ in 0..rec.contacts {
            let s: ContactRecord<S> = take(&mut rest)?;
            if Partner::from_code(s.partner).is_none() {
                return Err(BedError::Decode);
            }
            let slot = ContactEntry {
                partner: s.partner,
                history: ContactHistory {
                    tangential: TangentialState {
                        spring: cast(s.spring),
                    },
                    rolling: RollingState {
                        moment: cast(s.moment),
                    },
                },
            };
            // The saved slot index is the contact's place among the sphere's (slot order
            // in beds saved before the contact pool); only the order is kept.
            world
                .contacts
                .append(i, slot)
                .map_err(|_| BedError::Decode)?;
        }
    }
    if !rest.is_empty() {
        return Err(BedError::Decode);
    }
    world.step = h.step;
    world.ejected = h.ejected;
    world.reset_contact_peaks();
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bed::tests::graded;
    use crate::bed::{BedParams, place_lattice};
    use crate::contact::tangential::TangentialModel;

    type W = World<f64, 400, 8, 4096>;

    /// A small bed of `law`, stepped until it has contacts with history, saved; the
    /// format version it was saved with and its bytes.
    fn saved(law: LawChoice, graded: bool) -> (WorldConfig, u16, heapless::Vec<u8, 65536>) {
        let mut p = BedParams::new(200, 0.05, 0.5, 0.2, 3);
        if graded {
            p = p.with_coarse_substrate(3.0, 120);
        }
        p.sand = p.sand.with_law(law);
        p.wall = p.wall.with_law(law);
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        for _ in 0..20_000 {
            w.step().unwrap();
        }
        assert!(w.contact_count() > 50);
        let cfg = p.world_config().unwrap();
        let mut buf = [0u8; 65536];
        let n = save(&w, &cfg, &mut buf).unwrap();
        // After the 4 magic bytes, the version as a postcard varint (one byte below 128).
        let version = u16::from(buf[4]);
        (cfg, version, heapless::Vec::from_slice(&buf[..n]).unwrap())
    }

    #[test]
    fn each_law_is_saved_in_the_smallest_version_and_loads_back() {
        let other = LawChoice {
            tangential: TangentialModel::RescaleForce,
            rolling_damping: 0.3,
        };
        for (law, graded, version) in [
            (LawChoice::SEED, false, BED_FORMAT_VERSION),
            (LawChoice::SEED, true, GRADED_BED_FORMAT_VERSION),
            (other, false, LAW_BED_FORMAT_VERSION),
            (other, true, LAW_BED_FORMAT_VERSION),
        ] {
            let (cfg, v, bytes) = saved(law, graded);
            assert_eq!(v, version, "{law:?} graded={graded}");
            let mut w = W::new();
            let loaded = load(&mut w, &bytes).unwrap();
            assert_eq!(loaded, cfg);
            assert_eq!(loaded.sand.law(), law);
            // Saved again, the same bytes.
            let mut again = [0u8; 65536];
            let n = save(&w, &loaded, &mut again).unwrap();
            assert_eq!(&again[..n], &bytes[..]);
        }
    }

    #[test]
    fn a_bed_saved_in_f64_loads_into_an_f32_world_rounded() {
        let p = graded();
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        for _ in 0..40_000 {
            w.step().unwrap();
        }
        assert!(w.contact_count() > 100, "{} contacts", w.contact_count());
        let cfg = p.world_config().unwrap();
        let mut buf = [0u8; 64 * 1024];
        let n = save(&w, &cfg, &mut buf).unwrap();
        let mut v = World::<f32, 400, 6, 4096>::new();
        assert_eq!(
            load_converted::<f64, _, 400, 6, 4096, 400>(&mut v, &buf[..n]),
            Ok(cfg)
        );
        let (a, b) = (&w.grains(), &v.grains());
        assert_eq!((a.len(), v.steps()), (b.len(), w.steps()));
        for i in 0..a.len() {
            assert_eq!(b.pos[i].x, a.pos[i].x as f32);
            assert_eq!(b.vel[i].y, a.vel[i].y as f32);
            assert_eq!(b.radius[i], a.radius[i] as f32);
            for (s, t) in w.contacts_of(i).zip(v.contacts_of(i)) {
                assert_eq!(s.partner, t.partner);
                let h = s.history.tangential.spring as f32;
                assert_eq!(t.history.tangential.spring, h);
            }
        }
        assert_eq!(v.contact_count(), w.contact_count());
        // The bytes of one precision are refused as the other's.
        let mut u = World::<f32, 400, 6, 4096>::new();
        assert_eq!(load(&mut u, &buf[..n]), Err(BedError::Decode));
        // The loaded contacts fill the pool's first entries, one sphere after another
        // (a pool too small for them is refused: contact::store's tests).
        assert_eq!(v.contact_pool_peak(), v.contact_count());
        assert!(v.one_sphere_contact_peak() > 1);
    }
}
