//! Release look-ahead (DESIGN §2.5 item 3).
//!
//! Once the rover is free of contact and moving up, every free body falls under the
//! same g, so relative to the rover each sphere moves on a straight line. The rover is
//! released if no sphere is inside its swept circle (radius a/√2 + r_c about the centre
//! of mass, whatever its spin) now or within the horizon, and the circle clears the
//! floor and walls over the horizon.

use crate::math::{Real, Vec2};
use crate::world::World;

/// True when nothing can touch the rover's swept circle of radius `swept` within
/// `horizon` seconds.
pub fn clear_ahead<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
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
