//! Real-time set-up of a control thread (SPEC §6): SCHED_FIFO, locked memory, a
//! prefaulted stack. Each step that the system refuses (no CAP_SYS_NICE, a low
//! RLIMIT_MEMLOCK) is reported, not fatal: the loop still runs, and `cell status`
//! shows what it did not get.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealtimeRequest {
    /// SCHED_FIFO priority 1..=99; 0 keeps the default scheduler.
    pub fifo_priority: i32,
    pub lock_memory: bool,
    pub stack_prefault_bytes: usize,
}

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RealtimeOutcome {
    pub fifo: bool,
    pub mlocked: bool,
    /// The thread may run on fewer CPUs than the machine has (cpuset / affinity).
    pub pinned: bool,
    /// One line per refused step, naming the call and the errno.
    pub warnings: Vec<String>,
}

/// Applies `request` to the calling thread (memory locking is process-wide).
pub fn apply_to_current_thread(request: &RealtimeRequest) -> RealtimeOutcome {
    let mut outcome = RealtimeOutcome::default();
    if request.lock_memory {
        // SAFETY: plain syscall without pointers.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
            outcome.mlocked = true;
        } else {
            outcome.warnings.push(format!(
                "mlockall(MCL_CURRENT | MCL_FUTURE) failed: {} (raise LimitMEMLOCK / memlock in limits.conf)",
                std::io::Error::last_os_error()
            ));
        }
    }
    if request.fifo_priority > 0 {
        let param = libc::sched_param { sched_priority: request.fifo_priority };
        // SAFETY: `param` is valid for the call; 0 = the calling thread.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
            outcome.fifo = true;
        } else {
            outcome.warnings.push(format!(
                "sched_setscheduler(SCHED_FIFO, {}) failed: {} (needs CAP_SYS_NICE or LimitRTPRIO)",
                request.fifo_priority,
                std::io::Error::last_os_error()
            ));
        }
    }
    prefault_stack(request.stack_prefault_bytes);
    outcome.pinned = allowed_cpus().is_some_and(|n| n < online_cpus());
    outcome
}

/// Touches `bytes` of stack now so the loop never page-faults on a deeper call.
fn prefault_stack(bytes: usize) {
    const CHUNK: usize = 16 * 1024;
    #[inline(never)]
    fn touch(remaining: usize) {
        let mut chunk = [0u8; CHUNK];
        for page in chunk.iter_mut().step_by(4096) {
            // SAFETY: writing to a live local.
            unsafe { std::ptr::write_volatile(page, 1) };
        }
        std::hint::black_box(&chunk);
        if remaining > CHUNK {
            touch(remaining - CHUNK);
        }
    }
    if bytes > 0 {
        touch(bytes);
    }
}

fn allowed_cpus() -> Option<usize> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity fills it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return None;
        }
        Some(libc::CPU_COUNT(&set) as usize)
    }
}

fn online_cpus() -> usize {
    // SAFETY: sysconf has no memory arguments.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
    n.max(1) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plain_request_reports_what_it_got() {
        let out = apply_to_current_thread(&RealtimeRequest { fifo_priority: 0, lock_memory: false, stack_prefault_bytes: 256 * 1024 });
        assert!(!out.fifo && !out.mlocked && out.warnings.is_empty());
    }

    #[test]
    fn a_refused_step_is_a_warning_naming_the_call() {
        // An out-of-range priority is refused by every kernel, root or not.
        let out = apply_to_current_thread(&RealtimeRequest { fifo_priority: 1000, lock_memory: false, stack_prefault_bytes: 0 });
        assert!(!out.fifo);
        assert!(out.warnings[0].contains("sched_setscheduler(SCHED_FIFO, 1000)"), "{:?}", out.warnings);
    }
}
