//! The release test (DESIGN §2.5): once the rover is free of contact, is its launch
//! final? Two rules, chosen by [`ReleaseRule`].
//!
//! **`horizon`** (the study's, the default): the rover is released if no sphere is inside
//! its swept circle (radius a/√2 + r_c about the centre of mass, whatever its spin) now
//! or within a look-ahead horizon (10 ms), relative to the rover each sphere moving on a
//! straight line, and the circle clears the floor and walls over the horizon.
//!
//! **`flight`**: a proof that nothing can touch the rover during the rest of its flight
//! within the box. After its last contact the rover is a free body: its centre follows
//! the parabola c(t) = c₀ + v t − ½ g t² ŷ and it turns at a constant Ω (the torquer has
//! stopped). A sphere is either free as well, on p(t) = p₀ + u t − ½ g t² ŷ, or held up by
//! the bed, which keeps it above its free path by at most ½ g t². Relative to the rover a
//! sphere therefore moves on the straight line d(t) = d₀ + (u − v) t, within ½ g t² of it.
//! A contact needs the sphere's centre within r_c + r of the rover's inner square (side
//! 2h, turned by φ(t) = φ₀ + Ω t). The proof follows the distance δ(t) from the centre,
//! in the rover's frame, to that square by *conservative advancement*: δ changes no
//! faster than L = |u − v| + |Ω| |d| (distance to a convex set is 1-Lipschitz, and the
//! point moves at most that fast in the turning frame), so with a margin
//! m = δ − r_c − r − ½ g t² − ε > 0 at t nothing can touch before t + m / L. The floor is
//! proved the same way on the rover's lowest point, y_c − h (|cos φ| + |sin φ|) − r_c.
//! A sphere far from the rover's path is cleared at once by its distance to the rover's
//! circumscribed circle. The flight within the box ends at the first of: the rover's
//! circumscribed circle reaching a side wall's plane (beyond it the patch says nothing),
//! its apex (what follows is a landing, not this launch), and the end of the hop's
//! simulated time. A clumped rover is proved on the rounded square that envelops its
//! spheres. The assumption the proof cannot check is the bed's: a sphere in contact with
//! others is taken to be held up, not thrown at the rover by a collision after the test.

use crate::math::{Real, Vec2, lit, norm};
use crate::range::Range;
use crate::rover::RoverBody;
use crate::world::World;

/// True when nothing can touch the rover's swept circle of radius `swept` within
/// `horizon` seconds.
pub fn clear_ahead<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    swept: R,
    horizon: R,
) -> bool {
    let r = &world.rover;
    let g = &world.grains();
    for (((p, v), rad), a) in g
        .pos
        .iter()
        .zip(&g.vel)
        .zip(&g.radius)
        .zip(&g.active)
        .take(g.len())
    {
        if !*a {
            continue;
        }
        let d: Vec2<R> = *p - r.pos;
        let u: Vec2<R> = *v - r.vel;
        let uu = u.dot(&u);
        let t = if uu > R::ZERO {
            (-d.dot(&u) / uu).clamp_to(R::ZERO, horizon)
        } else {
            R::ZERO
        };
        let closest = d + u * t;
        let reach = swept + *rad;
        if closest.dot(&closest) < reach * reach {
            return false;
        }
    }
    // Floor: the centre's height is a concave parabola in t, so its minimum over the
    // horizon is at an end; the walls are linear in t.
    let gy = world.gravity();
    let y_end = r.pos.y + r.vel.y * horizon - R::HALF * gy * horizon * horizon;
    let x_end = r.pos.x + r.vel.x * horizon;
    let w = world.width();
    r.pos.y > swept
        && y_end > swept
        && r.pos.x > swept
        && x_end > swept
        && w - r.pos.x > swept
        && w - x_end > swept
}

/// Which test decides that the rover's launch is final ([`super::HopParams::release`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(rename_all = "snake_case")]
pub enum ReleaseRule {
    /// The swept circle over the look-ahead horizon ([`clear_ahead`]; the study's).
    #[default]
    Horizon,
    /// No contact over the rest of the flight within the box ([`clear_for_flight`]).
    Flight,
}

impl ReleaseRule {
    /// True for the study's rule (the default).
    pub fn is_horizon(&self) -> bool {
        *self == ReleaseRule::Horizon
    }

    /// The rule's name: `horizon` or `flight`.
    pub fn name(&self) -> &'static str {
        match self {
            ReleaseRule::Horizon => "horizon",
            ReleaseRule::Flight => "flight",
        }
    }
}

/// Look-ahead horizon of the `horizon` rule ([`super::HopParams::horizon`]; the study's
/// 10 ms).
pub static HORIZON: Range = Range::closed("release look-ahead horizon", "s", 0.0, 1.0);

/// Most advancement steps spent on one sphere (or the floor); a proof that needs more
/// (a sphere grazing the rover's path within ≈ 10⁻³ of its reach) is not found this
/// time, and the hop goes on.
pub const STEPS_PER_BODY: u32 = 4096;

/// Most advancement steps of one proof over all bodies (keeps one call's cost bounded).
pub const STEPS_PER_PROOF: u32 = 1 << 16;

/// The rover's free flight: its state after its last contact, as the proof extrapolates
/// it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight<R: Real> {
    /// Centre of mass (m).
    pub pos: Vec2<R>,
    /// Velocity (m/s).
    pub vel: Vec2<R>,
    /// Angle (rad).
    pub angle: R,
    /// Angular velocity Ω (rad/s).
    pub omega: R,
    /// Half side h of the inner square (m).
    pub half_inner: R,
    /// Corner radius r_c (m).
    pub corner_radius: R,
    /// Circumscribed radius h √2 + r_c (m).
    pub bound_radius: R,
    /// Gravity g (m/s², downwards).
    pub gravity: R,
}

impl<R: Real> Flight<R> {
    /// The flight of `body` under gravity `g`.
    pub fn of(body: &RoverBody<R>, gravity: R) -> Self {
        Flight {
            pos: body.pos,
            vel: body.vel,
            angle: body.angle,
            omega: body.omega,
            half_inner: body.half_inner,
            corner_radius: body.corner_radius,
            bound_radius: body.bound_radius,
            gravity,
        }
    }

    /// Safety margin ε of every proof: 10⁻⁴ of the circumscribed radius (3.5 µm for the
    /// study's rover), above the rounding of positions and angles in f32.
    fn margin(&self) -> R {
        self.bound_radius * lit::<R>(1.0e-4)
    }

    /// How long the flight within a box of width `width` lasts from now, at most
    /// `remaining` (the hop's simulated time left): until the circumscribed circle reaches
    /// a side wall's plane or the rover reaches its apex. `None` if the circle already
    /// crosses a wall's plane (a corner may be about to touch the wall).
    pub fn span(&self, width: R, remaining: R) -> Option<R> {
        let (x, vx, b) = (self.pos.x, self.vel.x, self.bound_radius);
        let mut span = remaining.max(R::ZERO);
        if !(x - b > R::ZERO && x + b < width) {
            return None;
        }
        if vx > R::ZERO {
            span = span.min((width - b - x) / vx);
        } else if vx < R::ZERO {
            span = span.min((x - b) / -vx);
        }
        if self.gravity > R::ZERO {
            span = span.min((self.vel.y / self.gravity).max(R::ZERO));
        }
        span.is_finite().then_some(span)
    }

    /// True if a sphere at `p` with velocity `u` and radius `r` cannot touch the rover
    /// within `span` seconds, free or held up by the bed (module docs). `budget` counts
    /// down the advancement steps left; a proof that runs out of them is not found.
    pub fn sphere_stays_clear(
        &self,
        p: &Vec2<R>,
        u: &Vec2<R>,
        r: R,
        span: R,
        budget: &mut u32,
    ) -> bool {
        let d0 = *p - self.pos;
        let w = *u - self.vel;
        let ww = w.dot(&w);
        let g = self.gravity;
        let eps = self.margin();
        let lift = R::HALF * g * span * span;
        // Outside the circumscribed circle over the whole span (|d| is convex in t).
        let far = self.bound_radius + r + lift + eps;
        let t_close = if ww > R::ZERO {
            (-d0.dot(&w) / ww).clamp_to(R::ZERO, span)
        } else {
            R::ZERO
        };
        let closest = d0 + w * t_close;
        if closest.dot(&closest) > far * far {
            return true;
        }
        let reach = self.corner_radius + r + eps;
        let h = self.half_inner;
        let speed = ww.sqrt();
        advance(span, budget, |t| {
            let d = d0 + w * t;
            let dist = norm(&d);
            // Receding from outside the circle: |d| only grows from here.
            if d.dot(&w) >= R::ZERO && dist > far {
                return None;
            }
            let phi = self.angle + self.omega * t;
            let (c, s) = (phi.cos(), phi.sin());
            let q = Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
            let e = Vec2::new(q.x - q.x.clamp_to(-h, h), q.y - q.y.clamp_to(-h, h));
            let margin = norm(&e) - reach - R::HALF * g * t * t;
            let rate = speed + self.omega.abs() * (dist + speed * (span - t)) + g * span;
            Some((margin, rate))
        })
    }

    /// True if the rover's lowest point stays above the floor (y = 0) for `span` seconds.
    pub fn floor_stays_clear(&self, span: R, budget: &mut u32) -> bool {
        let g = self.gravity;
        let eps = self.margin();
        let height = |t: R| self.pos.y + self.vel.y * t - R::HALF * g * t * t;
        // The centre's height is concave in t: its least value is at an end.
        if height(R::ZERO).min(height(span)) > self.bound_radius + eps {
            return true;
        }
        let h = self.half_inner;
        let rate = self.vel.y.abs()
            + g * span
            + h * lit::<R>(core::f64::consts::SQRT_2) * self.omega.abs();
        advance(span, budget, |t| {
            let phi = self.angle + self.omega * t;
            let lowest = height(t) - h * (phi.cos().abs() + phi.sin().abs()) - self.corner_radius;
            Some((lowest - eps, rate))
        })
    }
}

/// Conservative advancement over [0, `span`]: `at(t)` gives the margin to contact at t and
/// a bound on how fast it can shrink from t on (or `None`: clear from t on). Clear if the
/// margin stays positive up to `span`, stepping by margin / rate; not proved if it does
/// not, or after [`STEPS_PER_BODY`] steps or when `budget` runs out.
fn advance<R: Real>(span: R, budget: &mut u32, mut at: impl FnMut(R) -> Option<(R, R)>) -> bool {
    let mut t = R::ZERO;
    let mut steps = 0u32;
    loop {
        let Some((margin, rate)) = at(t) else {
            return true;
        };
        if !positive(margin) {
            return false;
        }
        if t >= span || !positive(rate) {
            return true;
        }
        if steps >= STEPS_PER_BODY || *budget == 0 {
            return false;
        }
        t = (t + margin / rate).min(span);
        steps += 1;
        *budget -= 1;
    }
}

/// `x > 0`, false for NaN: a margin or rate that is not a positive number proves nothing.
fn positive<R: Real>(x: R) -> bool {
    x > R::ZERO
}

/// True when nothing can touch the rover in `world` during the rest of its flight within
/// the box, at most `remaining` seconds (module docs): every active sphere and the floor
/// are proved clear. The caller makes sure the rover is free (no contact, torquer off).
pub fn clear_for_flight<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    remaining: R,
) -> bool {
    let flight = Flight::of(&world.rover, world.gravity());
    let Some(span) = flight.span(world.width(), remaining) else {
        return false;
    };
    let mut budget = STEPS_PER_PROOF;
    if !flight.floor_stays_clear(span, &mut budget) {
        return false;
    }
    let g = &world.grains();
    g.pos
        .iter()
        .zip(&g.vel)
        .zip(&g.radius)
        .zip(&g.active)
        .take(g.len())
        .all(|(((p, u), r), a)| !*a || flight.sphere_stays_clear(p, u, *r, span, &mut budget))
}
