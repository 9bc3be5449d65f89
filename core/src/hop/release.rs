//! The release test (DESIGN §2.5 item 3): once the rover is free of contact and moving
//! up, can it touch anything again on its way up?
//!
//! **What is proved.** Over the look-ahead window t ∈ [0, T], no sphere comes within
//! r + r_c of the rover's inner square (the exact rounded-square shape, turning at its
//! present spin), and the rover's circumscribed circle stays clear of the floor and side
//! walls. T is the hop's `horizon` (10 ms by default), cut short when the rover is above
//! every sphere the world can hold (its lowest possible point above the domain top +
//! 2 r_max: a sphere above the top is retired as ejecta) or reaches its apex (after the
//! apex it is landing, not launching).
//!
//! **Why a window and not the whole ascent.** Looked at over the whole ascent in the box,
//! the test also waits for spheres the rover meets long after it left the sand: on the
//! 2 400-sphere patch (μ 0.5, ω 1000 rad/s, seed 0) the rover leaves at 58 ms and flies
//! clear, then 0.3 s later and 7 cm above the bed it runs into ejecta that bounced off
//! the near side wall, and the hop it reports turns from θ = 37.6° to −2.4°. Those are
//! in-flight collisions in a walled box, not the launch (docs/NOTES.md, "Release").
//!
//! **Assumptions** (each tested in `tests/tests/hop_release.rs`):
//! 1. After its last contact the rover moves ballistically: x(t) = x₀ + v t + ½ g t²,
//!    φ(t) = φ₀ + ω t. It needs the torquer to have finished: while it runs, ω changes
//!    and only the rotation-free circle test below may prove a sphere clear.
//! 2. Every free sphere falls under the same g, so relative to the rover it moves on a
//!    straight line, p(t) = d + u t. A sphere held up by the bed falls less: it sits at
//!    most ½ g t² above that line, which is added to the reach as a margin.
//! 3. Spheres do not deflect one another into the rover's path after the test (the
//!    test is repeated every few steps while the DEM goes on, so a deflection seen
//!    before release is accounted for).
//!
//! **How** (per sphere, all in the rover's non-rotating centre frame): the closest
//! approach of the line to the centre over [0, T] decides most spheres at once: beyond the
//! circumscribed circle (R_b + r + margin) the sphere is clear, inside the inscribed one
//! (h + r_c + r) it will be hit. In between, the signed distance f(t) from the sphere's
//! centre to the turning rounded square, minus r + margin, is checked on the time
//! interval the line spends inside the circle by certified subdivision: f changes at most
//! L = |u| + |ω| (R_b + r + margin) per second there, so f(m) > L w at the midpoint m of an
//! interval of half-width w proves the whole interval clear; f(m) < 0 is a contact; else
//! the interval is halved. A sphere that needs more than [`EVALUATIONS_PER_SPHERE`]
//! evaluations is not proved clear (the DEM goes on and the test is repeated).

use crate::math::{Real, Vec2};
use crate::world::World;

/// Distance evaluations the subdivision may spend on one sphere before it gives up.
pub const EVALUATIONS_PER_SPHERE: u32 = 256;

/// Most intervals waiting on the subdivision's stack (depth of the bisection).
const STACK: usize = 40;

/// What the release test found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Verdict {
    /// Nothing can touch the rover on its way up: released.
    Clear,
    /// A sphere will touch it (under the assumptions), or it is not moving up, or its
    /// circle will touch the floor or a side wall.
    Contact,
    /// Not decided within the evaluation budget (or with the torquer running): test again.
    Unproven,
}

impl Verdict {
    /// True for [`Verdict::Clear`].
    pub fn is_clear(self) -> bool {
        self == Verdict::Clear
    }
}

/// Test the rover of `world` for release over the next `horizon` seconds (module doc).
pub fn release_verdict<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
    horizon: R,
) -> Verdict {
    let r = &world.rover;
    let g = world.gravity();
    let rb = r.bound_radius;
    let v = r.vel;
    if !v.y.is_finite() || v.y <= R::ZERO {
        return Verdict::Contact;
    }
    // End of the window: the horizon, above every sphere, or the apex.
    let top = world.height() + R::TWO * world.largest_radius() + rb;
    let rise = top - r.pos.y;
    let t_apex = if g > R::ZERO { v.y / g } else { R::MAX };
    let t_top = if rise <= R::ZERO {
        R::ZERO
    } else if g > R::ZERO {
        let disc = v.y * v.y - R::TWO * g * rise;
        if disc < R::ZERO {
            R::MAX
        } else {
            rise / (R::HALF * (v.y + disc.sqrt()))
        }
    } else {
        rise / v.y
    };
    let t_end = t_top.min(t_apex).min(horizon);
    if !t_end.is_finite() || t_end >= R::MAX {
        return Verdict::Unproven;
    }
    // The circle clears the floor (rising: lowest at t = 0) and the walls (x is linear).
    let x_end = r.pos.x + v.x * t_end;
    let w = world.width();
    if !(r.pos.y > rb && r.pos.x > rb && x_end > rb && w - r.pos.x > rb && w - x_end > rb) {
        return Verdict::Contact;
    }
    let margin = R::HALF * g * t_end * t_end;
    let spin_known = !world.torquer_running_next();
    let shape = Shape {
        half_inner: r.half_inner,
        corner_radius: r.corner_radius,
        angle: r.angle,
        omega: r.omega,
    };
    let gr = world.grains();
    let mut verdict = Verdict::Clear;
    for (((p, vel), rad), active) in gr
        .pos
        .iter()
        .zip(&gr.vel)
        .zip(&gr.radius)
        .zip(&gr.active)
        .take(gr.len())
    {
        if !*active {
            continue;
        }
        let d = *p - r.pos;
        let u = *vel - v;
        match sphere_verdict(&shape, d, u, *rad, margin, t_end, spin_known) {
            Verdict::Clear => {}
            Verdict::Contact => return Verdict::Contact,
            Verdict::Unproven => verdict = Verdict::Unproven,
        }
    }
    verdict
}

/// The rover's shape and rotation for the test.
struct Shape<R> {
    half_inner: R,
    corner_radius: R,
    angle: R,
    omega: R,
}

/// One sphere at `d` moving at `u` relative to the rover's centre, radius `radius`.
fn sphere_verdict<R: Real>(
    s: &Shape<R>,
    d: Vec2<R>,
    u: Vec2<R>,
    radius: R,
    margin: R,
    t_end: R,
    spin_known: bool,
) -> Verdict {
    let h = s.half_inner;
    let r_out = h * R::from_f64(core::f64::consts::SQRT_2) + s.corner_radius + radius + margin;
    let r_in = h + s.corner_radius + radius;
    let uu = u.dot(&u);
    let du = d.dot(&u);
    let t_close = if uu > R::ZERO {
        (-du / uu).clamp_to(R::ZERO, t_end)
    } else {
        R::ZERO
    };
    let closest = d + u * t_close;
    let c2 = closest.dot(&closest);
    if c2 >= r_out * r_out {
        return Verdict::Clear;
    }
    if c2 < r_in * r_in {
        return Verdict::Contact;
    }
    if !spin_known {
        return Verdict::Unproven;
    }
    if uu <= R::ZERO && s.omega == R::ZERO {
        // At rest relative to a rover that does not turn: the gap is constant.
        return if signed_gap(s, d, u, R::ZERO, radius + margin) > R::ZERO {
            Verdict::Clear
        } else {
            Verdict::Contact
        };
    }
    // The time interval the line spends inside the circle of radius r_out.
    let (t0, t1) = if uu > R::ZERO {
        let half = ((r_out * r_out - c2) / uu).sqrt();
        ((t_close - half).max(R::ZERO), (t_close + half).min(t_end))
    } else {
        (R::ZERO, t_end)
    };
    let lipschitz = uu.sqrt() + s.omega.abs() * r_out;
    let tol = R::EPSILON * R::from_f64(64.0) * r_out;
    let mut stack = [(R::ZERO, R::ZERO); STACK];
    let mut top = 1usize;
    if let Some(first) = stack.first_mut() {
        *first = (t0, t1);
    }
    let mut evaluations = 0u32;
    while top > 0 {
        top -= 1;
        let Some(&(a, b)) = stack.get(top) else {
            return Verdict::Unproven;
        };
        evaluations += 1;
        if evaluations > EVALUATIONS_PER_SPHERE {
            return Verdict::Unproven;
        }
        let m = R::HALF * (a + b);
        let half = R::HALF * (b - a);
        let f = signed_gap(s, d, u, m, radius + margin);
        if f < R::ZERO {
            return Verdict::Contact;
        }
        if f > lipschitz * half + tol {
            continue;
        }
        if top + 2 > STACK {
            return Verdict::Unproven;
        }
        if let Some(slot) = stack.get_mut(top) {
            *slot = (a, m);
        }
        if let Some(slot) = stack.get_mut(top + 1) {
            *slot = (m, b);
        }
        top += 2;
    }
    Verdict::Clear
}

/// Distance from the sphere's centre at time `t` to the turning inner square, minus
/// r_c and `reach` (the sphere's radius and the margin): negative in contact.
#[inline]
fn signed_gap<R: Real>(s: &Shape<R>, d: Vec2<R>, u: Vec2<R>, t: R, reach: R) -> R {
    let p = d + u * t;
    let phi = s.angle + s.omega * t;
    let (c, sn) = (phi.cos(), phi.sin());
    let q = Vec2::new(c * p.x + sn * p.y, -sn * p.x + c * p.y);
    let ex = (q.x.abs() - s.half_inner).max(R::ZERO);
    let ey = (q.y.abs() - s.half_inner).max(R::ZERO);
    (ex * ex + ey * ey).sqrt() - s.corner_radius - reach
}
