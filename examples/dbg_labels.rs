use boundary_fleet::boats::kinematic::KinematicRobot;
use boundary_fleet::comms::RingNetwork;
use boundary_fleet::control::spacing::SpacingLaw;
use boundary_fleet::estimation::Sample;
use boundary_fleet::estimation::fusion::FleetEstimator;
use boundary_fleet::field::{AnalyticPaperField, BoundaryField};
use boundary_fleet::geometry::*;
use boundary_fleet::metrics::delta;
use boundary_fleet::sampling::{CooperativeSampler, Observation};

fn arc_frac(poly: &[DVec2], p: DVec2) -> f64 {
    let n = poly.len();
    let mut best = (0, f64::INFINITY, 0.0);
    for i in 0..n {
        let (c, u) = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
        let d = c.distance(p);
        if d < best.1 {
            best = (i, d, u);
        }
    }
    let mut acc = 0.0;
    for i in 0..best.0 {
        acc += poly[i].distance(poly[i + 1]);
    }
    acc += best.2 * poly[best.0].distance(poly[(best.0 + 1) % n]);
    acc / perimeter(poly)
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(3);
    let oracle = args.get(2).map_or(false, |a| a == "oracle");
    let every: usize = std::env::var("EVERY")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10);
    let win: usize = std::env::var("WIN")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(133);
    let yv: f64 = std::env::var("Y")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10.0);
    let f = AnalyticPaperField::default();
    let dt = 0.1;
    let y = yv;
    let poly0 = f.polygon(0.0);
    let mut robots: Vec<KinematicRobot> = (0..n)
        .map(|i| KinematicRobot::new(poly0[i * 512 / n], &poly0))
        .collect();
    let mut sampler = CooperativeSampler::new(n, 40.0);
    let mut ring = RingNetwork::new(n, 0.0, 1);
    let mut est = FleetEstimator::new(n, 10, 2, win, 1.0, win as f64 * every as f64 * dt);
    let law = SpacingLaw {
        cruise: y,
        gain: 0.05,
        min_speed: 2.0,
        max_speed: 20.0,
    };
    let mut speeds = vec![y; n];
    let mut ev = vec![];
    for k in 0..4800 {
        let t = k as f64 * dt;
        if k % every == 0 {
            let obs: Vec<Option<Observation>> = robots
                .iter()
                .map(|r| {
                    let p = r.state().position;
                    Some(Observation {
                        t,
                        p,
                        zdot: f.normal_velocity(p, t),
                    })
                })
                .collect();
            let out = sampler.step(&obs, &mut ring, &mut ev);
            let poly = f.polygon(t);
            for (i, s) in out {
                let truth = arc_frac(&poly, s.p);
                if k % 200 == 0 {
                    println!(
                        "t={t} robot {i} s={:.4} true={:.4} diff={:.4}",
                        s.s.rem_euclid(1.0),
                        truth,
                        wrap_unit(s.s - truth)
                    );
                }
                let s2 = if oracle { Sample { s: truth, ..s } } else { s };
                est.add_sample(i, s2);
            }
            if sampler.enclosed_at().is_some() {
                for i in 0..n {
                    speeds[i] = law.speed(sampler.length(i), sampler.successor_length(i));
                }
            }
        }
        if k % 50 == 0 && sampler.enclosed_at().is_some() && t > 200.0 {
            if let Ok(fit) = est.estimate(t, 0, &mut ring) {
                let c = fit.curve(t, 400);
                if k % 20 == 0 {
                    println!(
                        "t={t} delta={:.4} lengths {:?}",
                        delta(&f.polygon(t), &c),
                        (0..n).map(|i| sampler.length(i) as i64).collect::<Vec<_>>()
                    );
                }
            }
        }
        let p1 = f.polygon(t + dt);
        for (i, r) in robots.iter_mut().enumerate() {
            r.step(&p1, speeds[i] * dt, dt);
        }
    }
}
