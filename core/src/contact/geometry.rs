//! Contact geometry: one pure function per pair of shapes (parry's `contact_ball_ball`
//! style), each returning `None` when the shapes are apart.
//!
//! Conventions: body i is the sphere (or the rover corner, for [`corner_wall`]); the unit
//! normal n points from body j to body i; the overlap δ > 0 while they touch. A pair so
//! deep that no normal is defined (coincident centres, a sphere centre inside the rover's
//! inner square) is reported with δ equal to the whole contact reach, which every caller's
//! penetration bound refuses.

use crate::math::{Real, Vec2};

/// Where and how deep two bodies touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry<R: Real> {
    /// Unit normal from body j to body i.
    pub normal: Vec2<R>,
    /// Overlap δ > 0 (m).
    pub overlap: R,
    /// Effective radius R* (1/R* = 1/R_i + 1/R_j; a flat face has R = ∞).
    pub r_star: R,
    /// Contact point relative to body i's centre of mass.
    pub lever_i: Vec2<R>,
    /// Contact point relative to body j's centre of mass (zero for a wall).
    pub lever_j: Vec2<R>,
}

/// A wall of the box: the floor y = 0 and the side walls x = 0 and x = W.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wall {
    /// y = 0, normal +y.
    Floor,
    /// x = 0, normal +x.
    Left,
    /// x = W, normal −x.
    Right,
}

impl Wall {
    /// The three walls, in the order contacts with them are evaluated.
    pub const ALL: [Wall; 3] = [Wall::Floor, Wall::Left, Wall::Right];

    /// Index of the wall (0 floor, 1 left, 2 right), as in [`super::Partner::Wall`].
    pub const fn index(self) -> u8 {
        match self {
            Wall::Floor => 0,
            Wall::Left => 1,
            Wall::Right => 2,
        }
    }

    /// Unit normal pointing into the box.
    #[inline]
    pub fn normal<R: Real>(self) -> Vec2<R> {
        match self {
            Wall::Floor => Vec2::new(R::ZERO, R::ONE),
            Wall::Left => Vec2::new(R::ONE, R::ZERO),
            Wall::Right => Vec2::new(-R::ONE, R::ZERO),
        }
    }

    /// Distance of point `p` from the wall, positive inside a box of width `width`.
    #[inline]
    pub fn gap<R: Real>(self, p: &Vec2<R>, width: R) -> R {
        match self {
            Wall::Floor => p.y,
            Wall::Left => p.x,
            Wall::Right => width - p.x,
        }
    }
}

/// Contact between sphere i (centre `pi`, radius `ri`) and sphere j.
#[inline]
pub fn sphere_sphere<R: Real>(
    pi: &Vec2<R>,
    ri: R,
    pj: &Vec2<R>,
    rj: R,
) -> Option<ContactGeometry<R>> {
    let d = *pi - *pj;
    let reach = ri + rj;
    let dist_sq = d.dot(&d);
    if dist_sq >= reach * reach {
        return None;
    }
    let dist = dist_sq.sqrt();
    let r_star = ri * rj / reach;
    if dist <= R::ZERO {
        return Some(too_deep(reach, r_star));
    }
    let normal = d / dist;
    let overlap = reach - dist;
    Some(ContactGeometry {
        normal,
        overlap,
        r_star,
        lever_i: normal * -(ri - R::HALF * overlap),
        lever_j: normal * (rj - R::HALF * overlap),
    })
}

/// Contact between a sphere (centre `p`, radius `r`) and `wall` of a box of `width`.
#[inline]
pub fn sphere_wall<R: Real>(p: &Vec2<R>, r: R, wall: Wall, width: R) -> Option<ContactGeometry<R>> {
    let (normal, overlap) = disc_wall(p, r, wall, width)?;
    Some(ContactGeometry {
        normal,
        overlap,
        r_star: r,
        lever_i: normal * -(r - overlap),
        lever_j: Vec2::zeros(),
    })
}

/// Contact between a rounded corner of the rover (centre `corner`, radius `r_c`) and
/// `wall`; the lever is taken about the rover's centre of mass `centre`.
#[inline]
pub fn corner_wall<R: Real>(
    corner: &Vec2<R>,
    r_c: R,
    centre: &Vec2<R>,
    wall: Wall,
    width: R,
) -> Option<ContactGeometry<R>> {
    let (normal, overlap) = disc_wall(corner, r_c, wall, width)?;
    Some(ContactGeometry {
        normal,
        overlap,
        r_star: r_c,
        lever_i: *corner - *centre - normal * (r_c - overlap),
        lever_j: Vec2::zeros(),
    })
}

/// The wall's normal and the overlap of a disc (centre `c`, radius `r`) with it, if any.
#[inline]
fn disc_wall<R: Real>(c: &Vec2<R>, r: R, wall: Wall, width: R) -> Option<(Vec2<R>, R)> {
    let overlap = r - wall.gap(c, width);
    (overlap > R::ZERO).then(|| (wall.normal(), overlap))
}

/// A square of half side `half_inner` swept by a disc of radius `corner_radius` (the
/// rover's cross-section, DESIGN §2.1), centred at `centre` and turned by `rot` =
/// (cos, sin) of its angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoundedSquare<R: Real> {
    /// Centre (m).
    pub centre: Vec2<R>,
    /// (cos, sin) of the rotation angle.
    pub rot: (R, R),
    /// Half side of the inner square, a/2 − r_c (m).
    pub half_inner: R,
    /// Corner radius r_c (m).
    pub corner_radius: R,
}

/// Contact between a sphere i (centre `p`, radius `r`) and the rounded square j. The
/// effective radius is the sphere's on a flat face (R = ∞ there) and that of sphere and
/// corner on a rounded corner.
#[inline]
pub fn sphere_rounded_square<R: Real>(
    p: &Vec2<R>,
    r: R,
    sq: &RoundedSquare<R>,
) -> Option<ContactGeometry<R>> {
    let d = *p - sq.centre;
    let (c, s) = sq.rot;
    // The sphere's centre in the square's frame, and the nearest point of the inner square.
    let q = Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
    let h = sq.half_inner;
    let cl = Vec2::new(q.x.clamp_to(-h, h), q.y.clamp_to(-h, h));
    let e = q - cl;
    let reach = sq.corner_radius + r;
    let dist_sq = e.dot(&e);
    if dist_sq >= reach * reach {
        return None;
    }
    let dist = dist_sq.sqrt();
    let at_corner = q.x.abs() > h && q.y.abs() > h;
    let r_star = if at_corner {
        r * sq.corner_radius / (r + sq.corner_radius)
    } else {
        r
    };
    if dist <= R::EPSILON * reach {
        return Some(too_deep(reach, r_star));
    }
    let nb = e / dist;
    let normal = Vec2::new(c * nb.x - s * nb.y, s * nb.x + c * nb.y);
    let overlap = reach - dist;
    let lever_i = normal * -(r - R::HALF * overlap);
    Some(ContactGeometry {
        normal,
        overlap,
        r_star,
        lever_i,
        lever_j: *p + lever_i - sq.centre,
    })
}

/// A contact too deep to have a normal: overlap = the whole reach.
fn too_deep<R: Real>(reach: R, r_star: R) -> ContactGeometry<R> {
    ContactGeometry {
        normal: Vec2::new(R::ZERO, R::ONE),
        overlap: reach,
        r_star,
        lever_i: Vec2::zeros(),
        lever_j: Vec2::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_pairs_are_symmetric_and_apart_is_none() {
        let (a, b) = (Vec2::new(0.0f64, 0.0), Vec2::new(1.5e-3, 0.0));
        let g = sphere_sphere(&a, 1.0e-3, &b, 1.0e-3).unwrap();
        let h = sphere_sphere(&b, 1.0e-3, &a, 1.0e-3).unwrap();
        assert_eq!(g.normal, -h.normal);
        assert_eq!(g.overlap, h.overlap);
        assert!((g.overlap - 0.5e-3).abs() < 1e-15);
        assert_eq!(g.r_star, 0.5e-3);
        assert!(sphere_sphere(&a, 1.0e-3, &Vec2::new(2.0e-3, 0.0), 1.0e-3).is_none());
        let deep = sphere_sphere(&a, 1.0e-3, &a, 1.0e-3).unwrap();
        assert_eq!(deep.overlap, 2.0e-3);
    }

    #[test]
    fn walls_push_into_the_box() {
        let w = 0.1f64;
        let f = sphere_wall(&Vec2::new(0.05, 0.9e-3), 1.0e-3, Wall::Floor, w).unwrap();
        assert_eq!(f.normal, Vec2::new(0.0, 1.0));
        assert!((f.overlap - 0.1e-3).abs() < 1e-15);
        let r = sphere_wall(&Vec2::new(w - 0.5e-3, 0.05), 1.0e-3, Wall::Right, w).unwrap();
        assert_eq!(r.normal, Vec2::new(-1.0, 0.0));
        assert!(sphere_wall(&Vec2::new(0.05, 0.05), 1.0e-3, Wall::Left, w).is_none());
    }

    #[test]
    fn a_rounded_square_has_flat_faces_and_round_corners() {
        let sq = RoundedSquare {
            centre: Vec2::new(0.0f64, 0.0),
            rot: (1.0, 0.0),
            half_inner: 0.024,
            corner_radius: 0.001,
        };
        // Below the bottom face: normal −y (from the square to the sphere), R* = r.
        let face = sphere_rounded_square(&Vec2::new(0.01, -0.0255), 1.0e-3, &sq).unwrap();
        assert!((face.normal.y + 1.0).abs() < 1e-12 && face.r_star == 1.0e-3);
        assert!((face.overlap - 0.5e-3).abs() < 1e-12);
        // Off a corner, along the diagonal: R* of sphere and corner.
        let k = 0.024 + 1.5e-3 / 2f64.sqrt();
        let corner = sphere_rounded_square(&Vec2::new(k, k), 1.0e-3, &sq).unwrap();
        assert!((corner.r_star - 0.5e-3).abs() < 1e-15);
        assert!((corner.overlap - 0.5e-3).abs() < 1e-12);
        assert!(sphere_rounded_square(&Vec2::new(0.0, 0.03), 1.0e-3, &sq).is_none());
        assert!(
            sphere_rounded_square(&Vec2::new(0.0, 0.0), 1.0e-3, &sq)
                .unwrap()
                .overlap
                > 1.0e-3
        );
    }
}
