//! A peer built from another contract cannot connect: the error says why.

use cell_contract::{qos::ServiceQos, FrameHeader, CONTRACT_VERSION_ATTRIBUTE};
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use cell_ipc::{CellNode, IpcError};

fn cell(tag: &str) -> String {
    format!("ipc{tag}{}", std::process::id())
}

/// A node of the cell `name` as any iceoryx2 program would make it: the cell's root and prefix.
fn plain_node(name: &str) -> Node<ipc::Service> {
    let config = cell_ipc::cell_config(&cell_contract::ServiceNames::new(name).unwrap()).unwrap();
    NodeBuilder::new().config(&config).create::<ipc::Service>().unwrap()
}

#[test]
fn a_service_of_another_contract_version_is_refused_with_a_clear_error() {
    let name = cell("ver");
    let old = plain_node(&name);
    let key = AttributeKey::try_from(CONTRACT_VERSION_ATTRIBUTE).unwrap();
    let value = AttributeValue::try_from("999").unwrap();
    let _service = old
        .service_builder(&format!("{name}/camera/frame").as_str().try_into().unwrap())
        .publish_subscribe::<[u8]>()
        .user_header::<FrameHeader>()
        .payload_alignment(Alignment::new(64).unwrap())
        .create_with_attributes(&AttributeSpecifier::new().define(&key, &value).unwrap())
        .unwrap();

    let node = CellNode::create(&name, "inference").unwrap();
    let Err(err) = node.frame_subscriber(&ServiceQos::frame(3, 2)) else { panic!("must be refused") };
    assert!(matches!(err, IpcError::ContractMismatch { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains(&format!("{name}/camera/frame")) && text.contains("contract version mismatch"), "{text}");
}

#[test]
fn a_service_with_another_payload_type_is_refused_with_a_clear_error() {
    let name = cell("type");
    let old = plain_node(&name);
    let _service = old
        .service_builder(&format!("{name}/health").as_str().try_into().unwrap())
        .publish_subscribe::<u64>()
        .create()
        .unwrap();
    let node = CellNode::create(&name, "camera").unwrap();
    let Err(err) = node.health_publisher(&ServiceQos::health(16, 4, 64)) else { panic!("must be refused") };
    assert!(matches!(err, IpcError::IncompatibleTypes { .. } | IpcError::ContractMismatch { .. }), "{err}");
    assert!(err.to_string().contains(&format!("{name}/health")), "{err}");
}

#[test]
fn same_contract_peers_connect_and_exchange_a_frame() {
    let name = cell("ok");
    let qos = ServiceQos::frame(2, 2);
    let layout = cell_contract::FrameLayout::new(64, 32);
    let a = CellNode::create(&name, "camera").unwrap();
    let b = CellNode::create(&name, "inference").unwrap();
    let publisher = a.frame_publisher(&qos, layout.payload_len()).unwrap();
    let subscriber = b.frame_subscriber(&qos).unwrap();
    cell_ipc::publish_frame(&publisher, layout, 41, |header, payload| {
        header.intrinsics = cell_contract::CameraIntrinsics { fx: 50.0, fy: 50.0, cx: 32.0, cy: 16.0 };
        payload.fill(0);
        let (rgb, depth) = cell_contract::split_payload_mut(&layout, payload);
        rgb.fill(200);
        depth.fill(0.75);
    })
    .unwrap();
    let mut seen = Vec::new();
    cell_ipc::drain_frames(&subscriber, |f| seen.push((f.header.header.sequence, f.rgb[5], f.depth[7])), |e| panic!("{e}")).unwrap();
    assert_eq!(seen, [(41, 200, 0.75)]);
    assert_eq!(a.port_counts(&a.names().camera_frame()), Some((1, 1)));
}
