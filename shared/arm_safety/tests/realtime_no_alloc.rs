//! The real-time path must not allocate: run every component under a counting global
//! allocator and require zero allocations on this thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use arm_safety::{
    CommandWatchdog, FaultLatch, JointReference, StopRamp, TorqueFilter, TrackingGuard, TrajectoryCheck,
    TrajectorySampler,
};
use cell_contract::TrajectoryPoint;

struct Counting;

thread_local! {
    // Const-initialised: reading it never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call unchanged to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn nothing_on_the_real_time_path_allocates() {
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let points: Vec<TrajectoryPoint> = (0..=200)
        .map(|i| {
            let s = i as f64 / 200.0;
            let mut p = TrajectoryPoint { time_from_start_s: 2.0 * s, q: q0, ..Default::default() };
            p.q[0] = 0.4 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            p.dq[0] = 0.4 / 2.0 * 30.0 * s * s * (1.0 - s) * (1.0 - s);
            p.ddq[0] = 0.4 / 4.0 * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
            p
        })
        .collect();
    let mut bad = points.clone();
    bad[50].dq[2] = f64::NAN;

    let count = allocations_in(|| {
        let check = TrajectoryCheck::default();
        assert!(check.check(&points, &q0, &[0.0; 7]).is_ok());
        assert!(check.check(&bad, &q0, &[0.0; 7]).is_err());
        let mut sampler = TrajectorySampler::new();
        let mut filter = TorqueFilter::new(1e-3, 0.95);
        let mut ramp = StopRamp::default();
        let guard = TrackingGuard::new(0.1);
        let mut watchdog = CommandWatchdog::new(50_000_000);
        let mut faults = FaultLatch::new();
        let mut last = JointReference::default();
        for tick in 0..2500u64 {
            let t = tick as f64 * 1e-3;
            last = sampler.sample(&points, t);
            let _ = guard.check(&last.q, &last.q);
            let tau = filter.apply(&[f64::NAN, 1.0, 2.0, 3.0, 4.0, 5.0, 1e300], &[0.0, 20.0, 0.0, -10.0, 0.0, 1.0, 0.0]);
            assert!(tau.iter().all(|v| v.is_finite()));
            watchdog.feed(tick * 1_000_000);
            if watchdog.is_expired(tick * 1_000_000 + 1) {
                faults.raise(1);
            }
        }
        let _ = sampler.sample(&points, 0.5); // backwards: search
        let mut moving = last;
        moving.dq = [1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 4.0];
        ramp.start(moving);
        while !ramp.is_at_rest() {
            ramp.step(1e-3);
        }
        filter.ramp_to_zero();
        filter.reset();
    });
    assert_eq!(count, 0, "allocations on the real-time path");
}
