use hop_core::bed::{BedParams, build_bed};
use hop_core::hop::{HopParams, RigidGround, run_hop, run_rigid_hop};
use hop_core::rover::RoverParams;
use hop_core::{Material, World};
#[test]
fn scratch_rigid() {
    for mu in [0.1, 0.3, 0.5, 0.7] {
        for omega in [100.0, 200.0, 400.0, 600.0, 800.0] {
            let mut w: Box<World<f64, 4, 4, 512>> = bytemuck::zeroed_box();
            let hop = HopParams::study(RoverParams::study(Material::sand(mu, 0.1)), omega);
            let t = std::time::Instant::now();
            let r = run_rigid_hop(&mut *w, &RigidGround::study(mu, 1e-4), &hop, &mut |_, _| {})
                .unwrap();
            let h = r.outcome.hop();
            eprintln!(
                "mu={mu} w={omega} {} atan={:.2} {:?} steps={} {:?}",
                r.outcome.name(),
                mu.atan().to_degrees(),
                h.map(|h| (
                    h.theta_deg,
                    h.speed,
                    h.spin_ratio,
                    h.release_time,
                    h.strikes
                )),
                r.steps,
                t.elapsed()
            );
        }
    }
}
#[test]
fn scratch_sand() {
    let mut w: Box<World<f64, 4096, 8, 16384>> = bytemuck::zeroed_box();
    let mut p = BedParams::new(2000, 0.12, 0.5, 0.1, 1);
    p.headroom = 0.1;
    let t = std::time::Instant::now();
    let b = build_bed(&mut *w, &p).unwrap();
    eprintln!("bed {:?} {:?}", b, t.elapsed());
    let hop = HopParams::study(RoverParams::study(Material::sand(0.5, 0.1)), 1000.0);
    let mut last = 0.0;
    let r = run_hop(&mut *w, &hop, p.mean_radius, &mut |s, _| {
        if s.time - last > 0.005 {
            last = s.time;
            eprintln!(
                "t={:.3} y={:.5} vx={:.4} vy={:.4} om={:.2} c={} sink={:.5}",
                s.time, s.y, s.vx, s.vy, s.omega, s.contacts, s.sinkage
            )
        }
    })
    .unwrap();
    eprintln!("{:?} {:?}", r, t.elapsed());
}
