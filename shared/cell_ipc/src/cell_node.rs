use core::fmt::Debug;

use cell_contract::{
    qos::ServiceQos, ArmCommand, ArmId, ArmState, FieldsHeader, FrameHeader, GraspCandidates, GripperCommand, HealthMessage, HoldingMoveRequest, HoldingMoveStatus, GraspAttemptStatus, TrialCommand,
    JointTrajectory, ServiceNames,
    SupervisorStatus,
    CONTRACT_VERSION, CONTRACT_VERSION_ATTRIBUTE, FRAME_PAYLOAD_ALIGNMENT,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use crate::IpcError;

pub type FramePublisher = Publisher<ipc::Service, [u8], FrameHeader>;
pub type FrameSubscriber = Subscriber<ipc::Service, [u8], FrameHeader>;
pub type FieldsPublisher = Publisher<ipc::Service, [f32], FieldsHeader>;
pub type FieldsSubscriber = Subscriber<ipc::Service, [f32], FieldsHeader>;
pub type HealthPublisher = Publisher<ipc::Service, HealthMessage, ()>;
pub type HealthSubscriber = Subscriber<ipc::Service, HealthMessage, ()>;
pub type StatusPublisher = Publisher<ipc::Service, SupervisorStatus, ()>;
pub type StatusSubscriber = Subscriber<ipc::Service, SupervisorStatus, ()>;
pub type ArmStatePublisher = Publisher<ipc::Service, ArmState, ()>;
pub type ArmStateSubscriber = Subscriber<ipc::Service, ArmState, ()>;
pub type TrajectoryPublisher = Publisher<ipc::Service, JointTrajectory, ()>;
pub type TrajectorySubscriber = Subscriber<ipc::Service, JointTrajectory, ()>;
pub type ArmCommandPublisher = Publisher<ipc::Service, ArmCommand, ()>;
pub type ArmCommandSubscriber = Subscriber<ipc::Service, ArmCommand, ()>;
pub type GripperCommandPublisher = Publisher<ipc::Service, GripperCommand, ()>;
pub type GripperCommandSubscriber = Subscriber<ipc::Service, GripperCommand, ()>;
pub type CandidatesPublisher = Publisher<ipc::Service, GraspCandidates, ()>;
pub type CandidatesSubscriber = Subscriber<ipc::Service, GraspCandidates, ()>;
pub type HoldingRequestPublisher = Publisher<ipc::Service, HoldingMoveRequest, ()>;
pub type HoldingRequestSubscriber = Subscriber<ipc::Service, HoldingMoveRequest, ()>;
pub type HoldingStatusPublisher = Publisher<ipc::Service, HoldingMoveStatus, ()>;
pub type HoldingStatusSubscriber = Subscriber<ipc::Service, HoldingMoveStatus, ()>;
pub type TrialCommandPublisher = Publisher<ipc::Service, TrialCommand, ()>;
pub type TrialCommandSubscriber = Subscriber<ipc::Service, TrialCommand, ()>;
pub type GraspStatusPublisher = Publisher<ipc::Service, GraspAttemptStatus, ()>;
pub type GraspStatusSubscriber = Subscriber<ipc::Service, GraspAttemptStatus, ()>;
pub type ControlNotifier = Notifier<ipc::Service>;
pub type ControlListener = Listener<ipc::Service>;

const STATUS_QOS: ServiceQos = ServiceQos::latest_value(4);
const ARM_STATE_QOS: ServiceQos = ServiceQos::arm_state();
const TRAJECTORY_QOS: ServiceQos = ServiceQos::trajectory();
const ARM_COMMAND_QOS: ServiceQos = ServiceQos::arm_command();
const CANDIDATES_QOS: ServiceQos = ServiceQos::candidates();
const FIELDS_QOS: ServiceQos = ServiceQos::fields();
/// A restarted planner or supervisor reads the other's last word at once (holding
/// moves, trial commands, grasp attempt status).
const HOLDING_QOS: ServiceQos = ServiceQos::latest_value(4);

/// One process's membership in a cell: its iceoryx2 node and the cell's names.
pub struct CellNode {
    node: Node<ipc::Service>,
    names: ServiceNames,
}

impl CellNode {
    /// Creates the node `<cell>/<process>`. SIGINT/SIGTERM make `Node::wait` and
    /// WaitSet runs return, which is how every process shuts down cleanly.
    pub fn create(cell: &str, process: &str) -> Result<Self, IpcError> {
        let names = ServiceNames::new(cell)
            .map_err(|reason| IpcError::InvalidName { name: cell.into(), reason })?;
        let node_name = names.node(process);
        let name: NodeName = node_name.as_str().try_into().map_err(|e| IpcError::InvalidName {
            name: node_name.clone(),
            reason: format!("{e:?}"),
        })?;
        crate::cell_root::prepare_cell_root(&names, &node_name)?;
        let config = crate::cell_root::cell_config(&names)?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .create::<ipc::Service>()
            .map_err(|e| IpcError::Node { node: node_name, reason: format!("{e:?}") })?;
        crate::cell_root::tighten_node_counter(&names);
        Ok(Self { node, names })
    }

    pub fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }

    pub fn names(&self) -> &ServiceNames {
        &self.names
    }

    /// The camera frame service: `[u8]` payload (RGB then depth) with a
    /// [`FrameHeader`] user header, 64-byte aligned so depth reads as `&[f32]`.
    pub fn frame_service(
        &self,
        qos: &ServiceQos,
    ) -> Result<PubSubFactory<ipc::Service, [u8], FrameHeader>, IpcError> {
        let name = self.names.camera_frame();
        let alignment = Alignment::new(FRAME_PAYLOAD_ALIGNMENT).expect("64 is a power of two");
        let builder = self
            .node
            .service_builder(&service_name(&name)?)
            .publish_subscribe::<[u8]>()
            .user_header::<FrameHeader>()
            .payload_alignment(alignment);
        let builder = apply_qos(builder, qos);
        builder
            .open_or_create_with_attributes(&contract_verifier())
            .map_err(|e| open_error(&name, e))
    }

    pub fn frame_publisher(&self, qos: &ServiceQos, max_payload_bytes: usize) -> Result<FramePublisher, IpcError> {
        let name = self.names.camera_frame();
        self.frame_service(qos)?
            .publisher_builder()
            .initial_max_slice_len(max_payload_bytes)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(qos.publisher_max_loans)
            .create()
            .map_err(|e| port_error(&name, "create publisher", e))
    }

    pub fn frame_subscriber(&self, qos: &ServiceQos) -> Result<FrameSubscriber, IpcError> {
        let name = self.names.camera_frame();
        self.frame_service(qos)?
            .subscriber_builder()
            .buffer_size(qos.subscriber_buffer)
            .create()
            .map_err(|e| port_error(&name, "create subscriber", e))
    }

    /// The dense fields service: `[f32]` planes with a [`FieldsHeader`] user header.
    fn fields_service(&self) -> Result<PubSubFactory<ipc::Service, [f32], FieldsHeader>, IpcError> {
        let name = self.names.inference_fields();
        let builder = self.node.service_builder(&service_name(&name)?).publish_subscribe::<[f32]>().user_header::<FieldsHeader>();
        apply_qos(builder, &FIELDS_QOS)
            .open_or_create_with_attributes(&contract_verifier())
            .map_err(|e| open_error(&name, e))
    }

    /// A fields publisher whose samples hold up to `max_values` f32 (the model's
    /// output size, known at start), preallocated.
    pub fn fields_publisher(&self, max_values: usize) -> Result<FieldsPublisher, IpcError> {
        let name = self.names.inference_fields();
        self.fields_service()?
            .publisher_builder()
            .initial_max_slice_len(max_values)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(FIELDS_QOS.publisher_max_loans)
            .create()
            .map_err(|e| port_error(&name, "create publisher", e))
    }

    pub fn fields_subscriber(&self) -> Result<FieldsSubscriber, IpcError> {
        let name = self.names.inference_fields();
        self.fields_service()?
            .subscriber_builder()
            .buffer_size(FIELDS_QOS.subscriber_buffer)
            .create()
            .map_err(|e| port_error(&name, "create subscriber", e))
    }

    fn fixed_service<T: Debug + ZeroCopySend>(
        &self,
        name: &str,
        qos: &ServiceQos,
    ) -> Result<PubSubFactory<ipc::Service, T, ()>, IpcError> {
        let builder = self.node.service_builder(&service_name(name)?).publish_subscribe::<T>();
        apply_qos(builder, qos)
            .open_or_create_with_attributes(&contract_verifier())
            .map_err(|e| open_error(name, e))
    }

    fn fixed_publisher<T: Debug + ZeroCopySend>(
        &self,
        name: &str,
        qos: &ServiceQos,
    ) -> Result<Publisher<ipc::Service, T, ()>, IpcError> {
        self.fixed_service::<T>(name, qos)?
            .publisher_builder()
            .max_loaned_samples(qos.publisher_max_loans)
            .create()
            .map_err(|e| port_error(name, "create publisher", e))
    }

    fn fixed_subscriber<T: Debug + ZeroCopySend>(
        &self,
        name: &str,
        qos: &ServiceQos,
    ) -> Result<Subscriber<ipc::Service, T, ()>, IpcError> {
        self.fixed_service::<T>(name, qos)?
            .subscriber_builder()
            .buffer_size(qos.subscriber_buffer)
            .create()
            .map_err(|e| port_error(name, "create subscriber", e))
    }

    pub fn health_publisher(&self, qos: &ServiceQos) -> Result<HealthPublisher, IpcError> {
        self.fixed_publisher(&self.names.health(), qos)
    }

    pub fn health_subscriber(&self, qos: &ServiceQos) -> Result<HealthSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.health(), qos)
    }

    /// The status keeps its last sample (history 1): `cell status` reads it at once.
    pub fn status_publisher(&self) -> Result<StatusPublisher, IpcError> {
        self.fixed_publisher(&self.names.supervisor_status(), &STATUS_QOS)
    }

    pub fn status_subscriber(&self) -> Result<StatusSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.supervisor_status(), &STATUS_QOS)
    }

    pub fn arm_state_publisher(&self, arm: ArmId) -> Result<ArmStatePublisher, IpcError> {
        self.fixed_publisher(&self.names.arm_state(arm), &ARM_STATE_QOS)
    }

    pub fn arm_state_subscriber(&self, arm: ArmId) -> Result<ArmStateSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.arm_state(arm), &ARM_STATE_QOS)
    }

    pub fn trajectory_publisher(&self, arm: ArmId) -> Result<TrajectoryPublisher, IpcError> {
        self.fixed_publisher(&self.names.trajectory(arm), &TRAJECTORY_QOS)
    }

    pub fn trajectory_subscriber(&self, arm: ArmId) -> Result<TrajectorySubscriber, IpcError> {
        self.fixed_subscriber(&self.names.trajectory(arm), &TRAJECTORY_QOS)
    }

    pub fn arm_command_publisher(&self, arm: ArmId) -> Result<ArmCommandPublisher, IpcError> {
        self.fixed_publisher(&self.names.arm_command(arm), &ARM_COMMAND_QOS)
    }

    pub fn arm_command_subscriber(&self, arm: ArmId) -> Result<ArmCommandSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.arm_command(arm), &ARM_COMMAND_QOS)
    }

    /// Gripper commands are rare: the arm-command QoS fits them.
    pub fn gripper_command_publisher(&self, arm: ArmId) -> Result<GripperCommandPublisher, IpcError> {
        self.fixed_publisher(&self.names.gripper_command(arm), &ARM_COMMAND_QOS)
    }

    pub fn gripper_command_subscriber(&self, arm: ArmId) -> Result<GripperCommandSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.gripper_command(arm), &ARM_COMMAND_QOS)
    }

    pub fn candidates_publisher(&self) -> Result<CandidatesPublisher, IpcError> {
        self.fixed_publisher(&self.names.inference_candidates(), &CANDIDATES_QOS)
    }

    pub fn candidates_subscriber(&self) -> Result<CandidatesSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.inference_candidates(), &CANDIDATES_QOS)
    }

    pub fn holding_request_publisher(&self) -> Result<HoldingRequestPublisher, IpcError> {
        self.fixed_publisher(&self.names.holding_request(), &HOLDING_QOS)
    }

    pub fn holding_request_subscriber(&self) -> Result<HoldingRequestSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.holding_request(), &HOLDING_QOS)
    }

    pub fn holding_status_publisher(&self) -> Result<HoldingStatusPublisher, IpcError> {
        self.fixed_publisher(&self.names.holding_status(), &HOLDING_QOS)
    }

    pub fn holding_status_subscriber(&self) -> Result<HoldingStatusSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.holding_status(), &HOLDING_QOS)
    }

    pub fn trial_command_publisher(&self) -> Result<TrialCommandPublisher, IpcError> {
        self.fixed_publisher(&self.names.trial_command(), &HOLDING_QOS)
    }

    pub fn trial_command_subscriber(&self) -> Result<TrialCommandSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.trial_command(), &HOLDING_QOS)
    }

    pub fn grasp_status_publisher(&self) -> Result<GraspStatusPublisher, IpcError> {
        self.fixed_publisher(&self.names.grasp_status(), &HOLDING_QOS)
    }

    pub fn grasp_status_subscriber(&self) -> Result<GraspStatusSubscriber, IpcError> {
        self.fixed_subscriber(&self.names.grasp_status(), &HOLDING_QOS)
    }

    /// Event service named like the pub-sub service it signals (iceoryx2 keys
    /// services by name and pattern, so both coexist).
    fn event_service(
        &self,
        name: &str,
    ) -> Result<iceoryx2::service::port_factory::event::PortFactory<ipc::Service>, IpcError> {
        self.node
            .service_builder(&service_name(name)?)
            .event()
            .max_notifiers(16)
            .max_listeners(8)
            .open_or_create_with_attributes(&contract_verifier())
            .map_err(|e| IpcError::Service {
                service: name.into(),
                operation: "open event service",
                reason: format!("{e:?}"),
            })
    }

    pub fn notifier(&self, service: &str) -> Result<Notifier<ipc::Service>, IpcError> {
        self.event_service(service)?
            .notifier_builder()
            .create()
            .map_err(|e| port_error(service, "create notifier", e))
    }

    pub fn listener(&self, service: &str) -> Result<Listener<ipc::Service>, IpcError> {
        self.event_service(service)?
            .listener_builder()
            .create()
            .map_err(|e| port_error(service, "create listener", e))
    }
}

impl CellNode {
    /// Publisher and subscriber counts of one of this cell's publish-subscribe
    /// services; `None` when it does not exist (or is of a type this binary does
    /// not know).
    pub fn port_counts(&self, service: &str) -> Option<(usize, usize)> {
        fn counts<P: Debug + IceoryxSend + ?Sized, H: Debug + ZeroCopySend>(
            f: PubSubFactory<ipc::Service, P, H>,
        ) -> (usize, usize) {
            let d = f.dynamic_config();
            (d.number_of_publishers(), d.number_of_subscribers())
        }
        let name = service_name(service).ok()?;
        let builder = self.node.service_builder(&name);
        if service == self.names.camera_frame() {
            builder.publish_subscribe::<[u8]>().user_header::<FrameHeader>().open().ok().map(counts)
        } else if service == self.names.health() {
            builder.publish_subscribe::<HealthMessage>().open().ok().map(counts)
        } else if service == self.names.supervisor_status() {
            builder.publish_subscribe::<SupervisorStatus>().open().ok().map(counts)
        } else if service == self.names.inference_candidates() {
            builder.publish_subscribe::<GraspCandidates>().open().ok().map(counts)
        } else if service == self.names.holding_request() {
            builder.publish_subscribe::<HoldingMoveRequest>().open().ok().map(counts)
        } else if service == self.names.holding_status() {
            builder.publish_subscribe::<HoldingMoveStatus>().open().ok().map(counts)
        } else {
            let arm = ArmId::ALL.into_iter().find(|a| {
                [self.names.arm_state(*a), self.names.arm_command(*a), self.names.trajectory(*a), self.names.gripper_command(*a)]
                    .contains(&service.to_owned())
            })?;
            if service == self.names.arm_state(arm) {
                builder.publish_subscribe::<ArmState>().open().ok().map(counts)
            } else if service == self.names.arm_command(arm) {
                builder.publish_subscribe::<ArmCommand>().open().ok().map(counts)
            } else if service == self.names.trajectory(arm) {
                builder.publish_subscribe::<JointTrajectory>().open().ok().map(counts)
            } else {
                builder.publish_subscribe::<GripperCommand>().open().ok().map(counts)
            }
        }
    }
}

fn service_name(name: &str) -> Result<ServiceName, IpcError> {
    name.try_into()
        .map_err(|e| IpcError::InvalidName { name: name.into(), reason: format!("{e:?}") })
}

fn contract_verifier() -> AttributeVerifier {
    let key = AttributeKey::try_from(CONTRACT_VERSION_ATTRIBUTE).expect("short constant key");
    let value = AttributeValue::try_from(CONTRACT_VERSION.to_string().as_str())
        .expect("short numeric value");
    AttributeVerifier::new()
        .require(&key, &value)
        .expect("a single attribute fits")
}

fn apply_qos<P: Debug + IceoryxSend + ?Sized, H: Debug + ZeroCopySend>(
    builder: iceoryx2::service::builder::publish_subscribe::Builder<P, H, ipc::Service>,
    qos: &ServiceQos,
) -> iceoryx2::service::builder::publish_subscribe::Builder<P, H, ipc::Service> {
    builder
        .max_publishers(qos.max_publishers)
        .max_subscribers(qos.max_subscribers)
        .max_nodes(qos.max_nodes)
        .subscriber_max_buffer_size(qos.subscriber_buffer)
        .subscriber_max_borrowed_samples(qos.subscriber_max_borrowed)
        .history_size(qos.history)
        .enable_safe_overflow(qos.safe_overflow)
}

fn open_error(service: &str, e: PublishSubscribeOpenOrCreateError) -> IpcError {
    use PublishSubscribeOpenError as O;
    let service = service.to_owned();
    match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(open) => match open {
            O::IncompatibleAttributes => IpcError::ContractMismatch {
                service,
                attribute: CONTRACT_VERSION_ATTRIBUTE,
                expected: CONTRACT_VERSION,
            },
            O::IncompatibleTypes => IpcError::IncompatibleTypes { service },
            O::DoesNotSupportRequestedMinBufferSize
            | O::DoesNotSupportRequestedMinHistorySize
            | O::DoesNotSupportRequestedMinSubscriberBorrowedSamples
            | O::DoesNotSupportRequestedAmountOfPublishers
            | O::DoesNotSupportRequestedAmountOfSubscribers
            | O::DoesNotSupportRequestedAmountOfNodes
            | O::IncompatibleOverflowBehavior => {
                IpcError::QosMismatch { service, detail: format!("{open:?}") }
            }
            other => IpcError::Service { service, operation: "open", reason: format!("{other:?}") },
        },
        other => IpcError::Service { service, operation: "open or create", reason: format!("{other:?}") },
    }
}

fn port_error(service: &str, operation: &'static str, e: impl Debug) -> IpcError {
    IpcError::Service { service: service.into(), operation, reason: format!("{e:?}") }
}

