//! QoS per service, chosen for its size and rate. iceoryx2 preallocates every
//! sample a publisher may ever hand out, about
//! `max_subscribers x (buffer + borrowed) + history + loans` (SPEC §5), so the
//! 19 MB camera frame gets few subscribers and a short buffer while small,
//! frequent messages get deep buffers.

/// QoS of one publish-subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceQos {
    pub max_publishers: usize,
    pub max_subscribers: usize,
    pub max_nodes: usize,
    pub subscriber_buffer: usize,
    pub subscriber_max_borrowed: usize,
    pub history: usize,
    pub publisher_max_loans: usize,
    /// Overwrite the oldest unread sample instead of blocking the publisher: a slow
    /// consumer must never stall the camera or a torque loop.
    pub safe_overflow: bool,
}

impl ServiceQos {
    /// Camera frames: one camera, a few consumers that want the newest frame.
    pub const fn frame(max_subscribers: usize, subscriber_buffer: usize) -> Self {
        Self {
            max_publishers: 1,
            max_subscribers,
            max_nodes: max_subscribers + 2,
            subscriber_buffer,
            subscriber_max_borrowed: 1,
            history: 0,
            publisher_max_loans: 1,
            safe_overflow: true,
        }
    }

    /// Dense fields: large (~ 11 channels x 768 x 768 x 4 B = 26 MB), low rate.
    pub const fn fields() -> Self {
        Self::frame(2, 1)
    }

    /// Small messages from many processes (heartbeats, events).
    pub const fn health(max_publishers: usize, max_subscribers: usize, buffer: usize) -> Self {
        Self {
            max_publishers,
            max_subscribers,
            max_nodes: max_publishers + max_subscribers,
            subscriber_buffer: buffer,
            subscriber_max_borrowed: 2,
            history: 0,
            publisher_max_loans: 2,
            safe_overflow: true,
        }
    }

    /// A latest-value topic that a late joiner reads at once (status, candidates).
    pub const fn latest_value(max_subscribers: usize) -> Self {
        Self {
            max_publishers: 1,
            max_subscribers,
            max_nodes: max_subscribers + 2,
            subscriber_buffer: 2,
            subscriber_max_borrowed: 1,
            history: 1,
            publisher_max_loans: 1,
            safe_overflow: true,
        }
    }

    /// 1 kHz arm state: deep enough that a 10 Hz reader loses nothing in a burst.
    pub const fn arm_state() -> Self {
        Self {
            max_publishers: 1,
            // The partner torque loop, planner, holding mover, trial runner, the
            // simulated camera, and tools (`cell arm`, tests' observers).
            max_subscribers: 8,
            max_nodes: 10,
            subscriber_buffer: 128,
            subscriber_max_borrowed: 2,
            history: 1,
            publisher_max_loans: 2,
            safe_overflow: true,
        }
    }

    /// Planner trajectories (~370 KB each): the planner and an operator tool publish,
    /// the arm's torque loop (and a recorder) subscribe; only the newest matters.
    pub const fn trajectory() -> Self {
        Self {
            max_publishers: 2,
            max_subscribers: 2,
            max_nodes: 6,
            subscriber_buffer: 1,
            subscriber_max_borrowed: 1,
            history: 0,
            publisher_max_loans: 1,
            safe_overflow: true,
        }
    }

    /// Arm commands and keepalives from the supervisor, the planner and tools. The
    /// buffer absorbs a burst; a flood overwrites the oldest, never blocks anyone.
    pub const fn arm_command() -> Self {
        Self {
            max_publishers: 6,
            max_subscribers: 2,
            max_nodes: 10,
            subscriber_buffer: 64,
            subscriber_max_borrowed: 1,
            history: 0,
            publisher_max_loans: 1,
            safe_overflow: true,
        }
    }

    /// Ranked grasp candidates (18 KB): inference publishes (or a tool replaying
    /// recorded candidates), the planner and a viewer subscribe; a late joiner gets
    /// the newest list at once.
    pub const fn candidates() -> Self {
        Self {
            max_publishers: 2,
            max_subscribers: 4,
            max_nodes: 8,
            subscriber_buffer: 4,
            subscriber_max_borrowed: 1,
            history: 1,
            publisher_max_loans: 1,
            safe_overflow: true,
        }
    }

    /// Samples one publisher preallocates.
    pub const fn samples_per_publisher(&self) -> usize {
        self.max_subscribers * (self.subscriber_buffer + self.subscriber_max_borrowed)
            + self.history
            + self.publisher_max_loans
    }

    /// Shared memory the publishers of this service need for `payload_bytes` samples.
    pub const fn shared_memory_bytes(&self, payload_bytes: usize) -> usize {
        self.max_publishers * self.samples_per_publisher() * payload_bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FrameLayout;

    #[test]
    fn zed_frame_service_fits_a_few_hundred_megabytes() {
        let frame = FrameLayout::new(2208, 1242).payload_len();
        let qos = ServiceQos::frame(3, 2);
        assert_eq!(qos.samples_per_publisher(), 3 * 3 + 1);
        let mb = qos.shared_memory_bytes(frame) / 1_000_000;
        assert!((150..250).contains(&mb), "{mb} MB");
    }
}
