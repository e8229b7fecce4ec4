//! The real-time thread allocates nothing after start-up: a counting global
//! allocator, armed only while the loop ticks, watches thousands of ticks of the
//! real loop (simulated FR3; real iceoryx2 ports on the I/O side, exchanged between
//! ticks) while it receives keepalives, a trajectory it tracks, a trajectory it
//! rejects and a stop.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use arm_control::ArmController;
use arm_control::point_to_point::append_quintic;
use cell_contract::{ArmCommand, ArmCommandKind, ArmId, ArmMode, CommandSource, JointTrajectory, MessageHeader};
use cell_ipc::CellNode;
use torque_loop::IoBridge;
use fr3_hardware::sim::SimFr3;
use fr3_hardware::Pacing;
use fr3_model::Fr3Model;
use torque_loop::rt_loop::RtLoop;
use torque_loop::{ArmBackend, LoopShared, TorqueLoopSettings};

struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            let first = ALLOCATIONS.fetch_add(1, Ordering::Relaxed) == 0;
            // NOALLOC_TRACE=1 prints where the first counted allocation came from.
            if first && std::env::var_os("NOALLOC_TRACE").is_some() {
                ARMED.with(|a| a.set(false));
                eprintln!("first allocation ({} bytes):\n{}", layout.size(), std::backtrace::Backtrace::force_capture());
                ARMED.with(|a| a.set(true));
            }
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Runs `f` with allocation counting on this thread; returns what it counted.
fn counted(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn the_loop_allocates_nothing_after_start_up() {
    let cell = format!("noalloc-{}", std::process::id());
    let loaded = cell_config::load_embedded_default().unwrap();
    let arm = ArmId::Right;
    let settings = TorqueLoopSettings::from_config(&loaded.config, arm, Pacing::FreeRunning);
    let model = Fr3Model::with_franka_hand();
    let mut backend = ArmBackend::Sim(Box::new(SimFr3::new(settings.sim.clone(), model)));
    let shared = Arc::new(LoopShared::default());
    // The I/O side runs between the counted ticks (in the process, on its own thread).
    let mut io = IoBridge::open(&cell, "torque_loop_right", arm, true, shared.clone()).unwrap();
    let first = fr3_hardware::ArmInterface::read(&mut backend).unwrap();
    let controller = ArmController::new(settings.controller, model, first.q);
    let mut rt = RtLoop::new(backend, controller, shared.clone(), Some(settings.cloth), 0);

    // The "planner" and "supervisor": another node in this process.
    let tool = CellNode::create(&cell, "tool").unwrap();
    let commands = tool.arm_command_publisher(arm).unwrap();
    let trajectories = tool.trajectory_publisher(arm).unwrap();
    let states = tool.arm_state_subscriber(arm).unwrap();
    let keepalive = |source| {
        commands.send_copy(ArmCommand::new(MessageHeader::now(0), ArmCommandKind::Keepalive, source)).unwrap();
    };
    let mut goal = first.q;
    goal[0] += 0.2;
    goal[3] += 0.2;
    let mut points = Vec::new();
    append_quintic(&mut points, &first.q, &goal, 0.5, 0.01);
    let mut message = JointTrajectory::new_boxed();
    message.trajectory_id = 42;
    message.count = points.len() as u32;
    message.points[..points.len()].copy_from_slice(&points);

    // Start-up: every port connected and every code path taken once.
    for _ in 0..500 {
        keepalive(CommandSource::Supervisor);
        assert!(rt.tick_once());
        io.exchange();
        while states.receive().unwrap().is_some() {}
    }

    let mut allocations = 0;
    keepalive(CommandSource::Supervisor);
    keepalive(CommandSource::Planner);
    message.header = MessageHeader::now(0);
    cell_ipc::send_trajectory(&trajectories, &message).unwrap();
    io.exchange();
    let mut tracked = 0;
    for tick in 0..3000 {
        if tick % 20 == 0 {
            keepalive(CommandSource::Supervisor);
            keepalive(CommandSource::Planner);
        }
        allocations += counted(|| assert!(rt.tick_once()));
        io.exchange();
        if rt.controller().mode() == ArmMode::Tracking {
            tracked += 1;
        }
        while states.receive().unwrap().is_some() {}
    }
    assert!(tracked > 300, "the trajectory was not tracked ({tracked} ticks)");
    assert_eq!(rt.controller().mode(), ArmMode::Holding);

    // A rejected trajectory (NaN) and a stop take the error paths.
    let mut bad = JointTrajectory::new_boxed();
    bad.header = MessageHeader::now(0);
    bad.count = 2;
    bad.points[1].time_from_start_s = 0.01;
    bad.points[1].q[2] = f64::NAN;
    cell_ipc::send_trajectory(&trajectories, &bad).unwrap();
    commands.send_copy(ArmCommand::new(MessageHeader::now(0), ArmCommandKind::Stop, CommandSource::Supervisor)).unwrap();
    for _ in 0..200 {
        allocations += counted(|| assert!(rt.tick_once()));
        io.exchange();
        while states.receive().unwrap().is_some() {}
    }
    assert_eq!(rt.controller().mode(), ArmMode::Faulted);
    assert!(shared.events.len() >= 2, "the rejection and the fault were reported");
    assert_eq!(allocations, 0, "the real-time loop allocated {allocations} times");
}
