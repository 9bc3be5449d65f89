//! Cell grid against an O(N²) brute-force oracle (DESIGN §2.3, STYLE §4.11.2, issue 2).
//!
//! Random configurations (positions, radii in [r_min, r_max], box size), no dynamics: the
//! spheres are added at rest, one `step()` with zero gravity builds the grid and the
//! contact histories. Checked: the overlaps `for_each_overlap` reports, and the partners of
//! the live contact pool entries, both equal the brute-force set {(i, j) : i < j, |x_i − x_j| <
//! r_i + r_j} ∪ {(i, wall) : the sphere crosses the wall}. Exact equality, no tolerance
//! (one step moves nothing: the forces before the first step are zero).

use std::collections::BTreeSet;

use hop_core::World;
use hop_core::contact::Partner;
use hop_core::contact::damping::DampingModel;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Real, Vec2};
use proptest::prelude::*;

type Set = BTreeSet<(usize, Partner2)>;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Partner2 {
    Sphere(usize),
    Wall(u8),
}

fn conv(p: Partner) -> Partner2 {
    match p {
        Partner::Sphere(j) => Partner2::Sphere(j as usize),
        Partner::Wall(w) => Partner2::Wall(w),
        Partner::Rover | Partner::RoverSphere(_) => panic!("no rover here"),
    }
}

fn brute<Rl: Real>(pos: &[(f64, f64)], rad: &[f64], width: f64) -> Set {
    // the oracle works on the engine's stored values (rounded to Rl) and the same
    // arithmetic order as the engine: d = p_i − p_j, |d|² < (r_i + r_j)²
    let mut s = Set::new();
    let n = pos.len();
    let p: Vec<(Rl, Rl)> = pos
        .iter()
        .map(|&(x, y)| (Rl::from_f64(x), Rl::from_f64(y)))
        .collect();
    let r: Vec<Rl> = rad.iter().map(|&r| Rl::from_f64(r)).collect();
    let w = Rl::from_f64(width);
    for i in 0..n {
        for j in i + 1..n {
            let (dx, dy) = (p[i].0 - p[j].0, p[i].1 - p[j].1);
            let reach = r[i] + r[j];
            if dx * dx + dy * dy < reach * reach {
                s.insert((i, Partner2::Sphere(j)));
            }
        }
        for (k, gap) in [p[i].1, p[i].0, w - p[i].0].into_iter().enumerate() {
            if r[i] - gap > Rl::ZERO {
                s.insert((i, Partner2::Wall(k as u8)));
            }
        }
    }
    s
}

fn config(width: f64, height: f64, r_min: f64, r_max: f64) -> WorldConfig {
    let mat = Material::sand(0.5, 0.1);
    WorldConfig {
        sand: mat,
        wall: mat,
        damping: DampingModel::Seed,
        width,
        height,
        gravity: 0.0,
        min_radius: r_min,
        max_radius: r_max,
        time_step: TimeStep::RayleighFraction(0.15),
        max_speed: 10.0,
        coarse_grain: 1.0,
    }
}

/// Keep only spheres whose overlaps stay below 0.3 R* (the engine refuses > 0.5 R*) and
/// with at most 6 contacts (K = 8 entries per sphere), so that one step always succeeds.
fn admissible(cands: &[(f64, f64, f64)]) -> (Vec<(f64, f64)>, Vec<f64>) {
    let mut pos: Vec<(f64, f64)> = Vec::new();
    let mut rad: Vec<f64> = Vec::new();
    let mut deg: Vec<usize> = Vec::new();
    'next: for &(x, y, r) in cands {
        let mut touching = Vec::new();
        for (k, (&(px, py), &pr)) in pos.iter().zip(&rad).enumerate() {
            let d = ((x - px).powi(2) + (y - py).powi(2)).sqrt();
            let reach = r + pr;
            if d < reach {
                let r_star = r * pr / reach;
                if reach - d > 0.3 * r_star || deg[k] >= 6 {
                    continue 'next;
                }
                touching.push(k);
            }
        }
        if touching.len() > 5 || r - y > 0.3 * r || r - x > 0.3 * r {
            continue;
        }
        for k in touching.iter() {
            deg[*k] += 1;
        }
        deg.push(touching.len() + 3);
        pos.push((x, y));
        rad.push(r);
    }
    (pos, rad)
}

fn check<Rl: Real>(
    width: f64,
    height: f64,
    r_min: f64,
    r_max: f64,
    cands: &[(f64, f64, f64)],
) -> (usize, usize) {
    let cands: Vec<(f64, f64, f64)> = cands
        .iter()
        .map(|&(u, v, s)| (u * width, v * height, r_min + s * (r_max - r_min)))
        .collect();
    let mut cands = cands;
    // right-wall admissibility too
    cands.retain(|&(x, _, r)| r - (width - x) <= 0.3 * r);
    let (pos, rad) = admissible(&cands);
    let mut w: Box<World<Rl, 256, 8, 4096>> = bytemuck::zeroed_box();
    w.configure(&config(width, height, r_min, r_max)).unwrap();
    for (&(x, y), &r) in pos.iter().zip(&rad) {
        w.add_sphere(Vec2::new(Rl::from_f64(x), Rl::from_f64(y)), Rl::from_f64(r))
            .unwrap();
    }
    let expected = brute::<Rl>(&pos, &rad, width);
    w.step().expect("one step of an admissible configuration");
    let mut seen = Set::new();
    w.for_each_overlap(|i, p, _| {
        assert!(seen.insert((i, conv(p))), "pair reported twice: {i} {p:?}");
    });
    assert_eq!(seen, expected, "for_each_overlap vs brute force");
    let mut slots = Set::new();
    for i in 0..pos.len() {
        for s in w.contacts_of(i) {
            if let Some(p) = Partner::from_code(s.partner) {
                assert!(slots.insert((i, conv(p))));
            }
        }
    }
    assert_eq!(slots, expected, "contact pool vs brute force");
    assert_eq!(w.contact_count(), expected.len());
    (pos.len(), expected.len())
}

fn cand() -> impl Strategy<Value = (f64, f64, f64)> {
    (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    /// Sparse to dense random configurations in boxes of random size.
    #[test]
    fn grid_matches_brute_force_f64(
        width in 0.004f64..0.03,
        height in 0.004f64..0.03,
        r_mean in 3e-4f64..8e-4,
        spread in 0.0f64..0.4,
        cands in prop::collection::vec(cand(), 1..250),
    ) {
        let (r_min, r_max) = (r_mean * (1.0 - spread), r_mean * (1.0 + spread));
        prop_assume!(width >= 4.0 * r_max && height >= 4.0 * r_max);
        check::<f64>(width, height, r_min, r_max, &cands);
    }

    #[test]
    fn grid_matches_brute_force_f32(
        width in 0.004f64..0.03,
        height in 0.004f64..0.03,
        r_mean in 3e-4f64..8e-4,
        spread in 0.0f64..0.4,
        cands in prop::collection::vec(cand(), 1..250),
    ) {
        let (r_min, r_max) = (r_mean * (1.0 - spread), r_mean * (1.0 + spread));
        prop_assume!(width >= 4.0 * r_max && height >= 4.0 * r_max);
        check::<f32>(width, height, r_min, r_max, &cands);
    }

    /// Dense: a jittered lattice at a pitch just around the largest diameter, so that
    /// many pairs straddle cell edges at nearly touching distance.
    #[test]
    fn grid_matches_brute_force_dense_lattice(
        cols in 4usize..14,
        jitter in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0.0f64..=1.0), 200),
        squeeze in 0.97f64..1.03,
    ) {
        let r_min = 5.0e-4;
        let r_max = 7.0e-4;
        let pitch = 2.0 * r_max * squeeze;
        let width = cols as f64 * pitch;
        let height = 16.0 * pitch;
        let mut c = Vec::new();
        for (k, &(jx, jy, s)) in jitter.iter().enumerate() {
            let (row, col) = (k / cols, k % cols);
            let x = (col as f64 + 0.5) * pitch + jx * 0.1 * r_max;
            let y = (row as f64 + 0.5) * pitch + jy * 0.1 * r_max;
            if y < height {
                c.push(((x / width).clamp(0.0, 1.0), (y / height).clamp(0.0, 1.0), s));
            }
        }
        check::<f64>(width, height, r_min, r_max, &c);
    }
}

/// Edge cases: spheres exactly on cell edges, on the box boundary, and at the top.
#[test]
fn grid_edge_cases() {
    let (r_min, r_max) = (5e-4, 5e-4);
    let width = 0.01; // 10 cells of 1 mm
    let height = 0.005;
    let mut c = Vec::new();
    let floor = 0.8 * r_max / height; // touching the floor (overlap 0.2 r)
    for k in 0..=10 {
        let u = k as f64 / 10.0; // x on every cell edge; neighbours exactly 2r apart
        c.push((u, floor, 0.0));
        c.push((u, 1.0, 0.0)); // at the top of the domain
        c.push((u, 0.5, 0.0)); // on a horizontal cell edge (y = 2.5 mm)
    }
    c.push((0.04, 0.3, 0.0)); // crossing the left wall
    c.push((0.96, 0.3, 0.0)); // crossing the right wall
    let (n, k) = check::<f64>(width, height, r_min, r_max, &c);
    eprintln!("edge cases: {n} spheres, {k} contacts");
    assert!(k >= 10, "edge-case configuration has too few contacts");
    check::<f32>(width, height, r_min, r_max, &c);
}

/// The random configurations are not vacuous: a dense draw keeps many spheres and contacts.
#[test]
fn random_configurations_have_contacts() {
    let mut rng = hop_tests::SplitMix::new(5);
    let c: Vec<(f64, f64, f64)> = (0..250)
        .map(|_| (rng.unit(), rng.unit(), rng.unit()))
        .collect();
    let (n, k) = check::<f64>(0.012, 0.012, 4e-4, 8e-4, &c);
    eprintln!("dense random draw: {n} spheres kept of 250, {k} contacts");
    assert!(n > 40 && k >= 10, "{n} spheres, {k} contacts");
}
