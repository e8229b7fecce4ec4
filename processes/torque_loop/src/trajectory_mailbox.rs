//! A one-slot hand-off of a 370 KB trajectory from the I/O thread to the real-time
//! thread without locks or allocation: the slot is owned by whoever its state says.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicU8, Ordering};

use cell_contract::JointTrajectory;

const FREE: u8 = 0;
const WRITING: u8 = 1;
const READY: u8 = 2;

pub struct TrajectoryMailbox {
    state: AtomicU8,
    slot: UnsafeCell<Box<JointTrajectory>>,
}

// SAFETY: the slot is only touched by the side that owns it according to `state`
// (FREE/WRITING: the writer; READY: the reader), with acquire/release ordering.
unsafe impl Sync for TrajectoryMailbox {}

impl Default for TrajectoryMailbox {
    fn default() -> Self {
        Self { state: AtomicU8::new(FREE), slot: UnsafeCell::new(JointTrajectory::new_boxed()) }
    }
}

impl TrajectoryMailbox {
    /// Writer side: copies `trajectory` in unless the reader has not taken the last
    /// one yet (then false; try again later).
    pub fn offer(&self, trajectory: &JointTrajectory) -> bool {
        if self.state.compare_exchange(FREE, WRITING, Ordering::Acquire, Ordering::Relaxed).is_err() {
            return false;
        }
        // SAFETY: WRITING gives the writer exclusive access.
        unsafe { (**self.slot.get()).copy_from(trajectory) };
        self.state.store(READY, Ordering::Release);
        true
    }

    /// Reader side: hands a waiting trajectory to `take`, then frees the slot.
    pub fn take<R>(&self, take: impl FnOnce(&JointTrajectory) -> R) -> Option<R> {
        if self.state.load(Ordering::Acquire) != READY {
            return None;
        }
        // SAFETY: READY gives the reader exclusive access until it stores FREE.
        let result = take(unsafe { &*self.slot.get() });
        self.state.store(FREE, Ordering::Release);
        Some(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_trajectory_at_a_time() {
        let mailbox = TrajectoryMailbox::default();
        let mut t = JointTrajectory::new_boxed();
        t.trajectory_id = 1;
        assert!(mailbox.offer(&t));
        t.trajectory_id = 2;
        assert!(!mailbox.offer(&t), "the first one was not taken yet");
        assert_eq!(mailbox.take(|t| t.trajectory_id), Some(1));
        assert_eq!(mailbox.take(|t| t.trajectory_id), None);
        assert!(mailbox.offer(&t));
        assert_eq!(mailbox.take(|t| t.trajectory_id), Some(2));
    }

    #[test]
    fn hand_off_across_threads() {
        let mailbox = std::sync::Arc::new(TrajectoryMailbox::default());
        let writer = {
            let mailbox = mailbox.clone();
            std::thread::spawn(move || {
                let mut t = JointTrajectory::new_boxed();
                for id in 1..=200u64 {
                    t.trajectory_id = id;
                    t.points[100].q[3] = id as f64;
                    while !mailbox.offer(&t) {
                        std::thread::yield_now();
                    }
                }
            })
        };
        let mut last = 0;
        while last < 200 {
            if let Some((id, q)) = mailbox.take(|t| (t.trajectory_id, t.points[100].q[3])) {
                assert_eq!(q, id as f64, "torn trajectory");
                assert_eq!(id, last + 1);
                last = id;
            }
        }
        writer.join().unwrap();
    }
}
