use arm_safety::*;
use cell_contract::TrajectoryPoint;
use std::time::Instant;
#[test]
fn timing() {
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let n = 2048;
    let points: Vec<TrajectoryPoint> = (0..n).map(|i| {
        let s = i as f64 / (n - 1) as f64;
        let mut p = TrajectoryPoint { time_from_start_s: 20.47 * s, q: q0, ..Default::default() };
        for j in 0..7 {
            p.q[j] = q0[j] + 0.4 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            p.dq[j] = 0.4 / 20.47 * 30.0 * s * s * (1.0 - s) * (1.0 - s);
            p.ddq[j] = 0.4 / (20.47f64*20.47) * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
        }
        p
    }).collect();
    let c = TrajectoryCheck::default();
    let t = Instant::now();
    for _ in 0..100 { assert!(std::hint::black_box(c.check(&points, &q0, &[0.0; 7])).is_ok()); }
    println!("check 2048 points: {:?}", t.elapsed() / 100);
    let mut s = TrajectorySampler::new();
    let t = Instant::now();
    let mut acc = 0.0;
    for k in 0..20470 { acc += s.sample(&points, k as f64 * 1e-3).q[0]; }
    println!("sample: {:?}/call {acc}", t.elapsed() / 20470);
    let mut r = StopRamp::default();
    let mut refr = JointReference::at_rest(q0); refr.dq = [2.0, -2.0, 1.0, -1.0, 4.0, -3.0, 5.0];
    r.start(refr);
    let t = Instant::now(); let mut k = 0;
    while !r.is_at_rest() { std::hint::black_box(r.step(1e-3)); k += 1; }
    println!("stop step: {:?}/call over {k}", t.elapsed() / k);
}
