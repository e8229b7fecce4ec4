//! The two ways a frame can cross the process boundary.

use clap::ValueEnum;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Transport {
    /// iceoryx2 publish-subscribe in shared memory, subscriber woken by an iceoryx2 event.
    #[value(name = "iceoryx2")]
    Iceoryx2,
    /// The same iceoryx2 service, the subscriber busy-polling `receive()` as a
    /// real-time loop reads its inputs: the transport alone, without the wake-up.
    #[value(name = "iceoryx2-poll")]
    Iceoryx2Poll,
    /// Unix domain stream socket (SOCK_STREAM), the same header + payload bytes copied.
    #[value(name = "uds")]
    Uds,
}

impl Transport {
    pub const ALL: [Transport; 3] = [Transport::Iceoryx2, Transport::Iceoryx2Poll, Transport::Uds];

    pub fn name(self) -> &'static str {
        match self {
            Transport::Iceoryx2 => "iceoryx2",
            Transport::Iceoryx2Poll => "iceoryx2-poll",
            Transport::Uds => "uds",
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
