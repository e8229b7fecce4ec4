"""The cell's iceoryx2 conventions (`cell_ipc::CellNode`) in Python: node and
service names under `<cell>/`, the contract-version attribute every service is
opened with, and the QoS of each service. A port that differs in any of these
from the Rust side does not connect, so each function here mirrors one in
`shared/cell_ipc/src/cell_node.rs`."""

from __future__ import annotations

import ctypes
import os
import re

import iceoryx2 as iox

from .frame_contract import (
    CONTRACT_VERSION,
    CONTRACT_VERSION_ATTRIBUTE,
    EVENT_MAX_LISTENERS,
    EVENT_MAX_NOTIFIERS,
    ServiceQos,
)

_CELL_NAME = re.compile(r"[A-Za-z0-9_-]{1,32}")

# iceoryx2 warns on every start that it runs on its built-in config (there is no
# iceoryx2.toml, by design: all processes of a cell share the defaults, with the
# cell's own root and prefix). Its errors still show; IOX2_LOG_LEVEL=Warn brings
# the rest back.
iox.set_log_level_from_env_or(iox.LogLevel.Error)


class IpcError(RuntimeError):
    pass


def check_cell_name(cell: str) -> str:
    # It becomes part of iceoryx2 file names (`ServiceNames::new`).
    if not _CELL_NAME.fullmatch(cell):
        raise IpcError(f"cell name {cell!r}: expected 1..=32 characters of [A-Za-z0-9_-]")
    return cell


def cell_root(cell: str) -> str:
    """`/tmp/iox2-<cell>/`: the cell's iceoryx2 management files (`cell_ipc::cell_root`)."""
    return f"/tmp/iox2-{check_cell_name(cell)}/"


def cell_file_prefix(cell: str) -> str:
    """`iox2_<tag>.`, the tag the 32-bit FNV-1a hash of the cell's name: the start of
    the cell's files (`cell_ipc::cell_file_prefix`)."""
    tag = 0x811C9DC5
    for b in check_cell_name(cell).encode():
        tag = ((tag ^ b) * 0x01000193) & 0xFFFFFFFF
    return f"iox2_{tag:08x}."


def cell_config(cell: str):
    """The host's iceoryx2 config with the cell's root and file prefix, as
    `cell_ipc::cell_config` makes it: a node elsewhere would not see the cell."""
    root = cell_root(cell)
    try:
        os.mkdir(root, 0o700)
    except FileExistsError:
        pass
    st = os.lstat(root)
    if st.st_uid != os.geteuid() and os.geteuid() != 0:
        raise IpcError(f"{root} belongs to uid {st.st_uid} with mode {st.st_mode & 0o777:o}; the cell's iceoryx2 files are its user's only: run as that user")
    config = iox.config.global_config()
    config.global_cfg.root_path = iox.Path.new(root)
    config.global_cfg.prefix = iox.FileName.new(cell_file_prefix(cell))
    return config


def create_node(cell: str, process: str) -> iox.Node:
    name = f"{check_cell_name(cell)}/{process}"
    config = cell_config(cell)
    try:
        # Signals stay Python's: the bridge's own handlers end its loop cleanly.
        builder = iox.NodeBuilder.new().name(iox.NodeName.new(name)).config(config).signal_handling_mode(iox.SignalHandlingMode.Disabled)
        return builder.create(iox.ServiceType.Ipc)
    except Exception as e:  # the binding raises its own exception types
        raise IpcError(f"iceoryx2 node {name}: {e!r} (the cell's iceoryx2 files belong to its user: run as that user)") from e


def contract_verifier() -> iox.AttributeVerifier:
    """Requires `cell.contract_version = CONTRACT_VERSION`; on creation it becomes the
    service's attribute, as `open_or_create_with_attributes` does in Rust."""
    return iox.AttributeVerifier.new().require(iox.AttributeKey.new(CONTRACT_VERSION_ATTRIBUTE), iox.AttributeValue.new(str(CONTRACT_VERSION)))


def service_name(cell: str, suffix: str) -> iox.ServiceName:
    return iox.ServiceName.new(f"{cell}/{suffix}")


def apply_qos(builder, qos: ServiceQos):
    return (
        builder.max_publishers(qos.max_publishers)
        .max_subscribers(qos.max_subscribers)
        .max_nodes(qos.max_nodes)
        .subscriber_max_buffer_size(qos.subscriber_buffer)
        .subscriber_max_borrowed_samples(qos.subscriber_max_borrowed)
        .history_size(qos.history)
        .enable_safe_overflow(qos.safe_overflow)
    )


def open_error(service: str, e: Exception) -> IpcError:
    text = repr(e)
    if "IncompatibleAttributes" in text:
        why = f"it was created with another {CONTRACT_VERSION_ATTRIBUTE} than {CONTRACT_VERSION} (a peer built from another contract version)"
    elif "IncompatibleTypes" in text:
        why = "its payload or user header type differs (name, size or alignment: frame_contract.py is out of step with cell_contract)"
    elif "DoesNotSupport" in text or "IncompatibleOverflowBehavior" in text:
        why = "its QoS differs from this cell description's ([qos.*] of cell.toml)"
    else:
        why = "see the iceoryx2 error"
    return IpcError(f"service {service}: cannot open or create it: {why}: {text}")


def pubsub_service(node: iox.Node, cell: str, suffix: str, payload, qos: ServiceQos, user_header=None, payload_alignment: int | None = None):
    builder = node.service_builder(service_name(cell, suffix)).publish_subscribe(payload)
    if user_header is not None:
        builder = builder.user_header(user_header)
    if payload_alignment is not None:
        builder = builder.payload_alignment(iox.Alignment.new(payload_alignment))
    try:
        return apply_qos(builder, qos).open_or_create_with_attributes(contract_verifier())
    except Exception as e:
        raise open_error(f"{cell}/{suffix}", e) from e


def notifier(node: iox.Node, cell: str, suffix: str) -> iox.Notifier:
    """The event service named like the topic it signals (`CellNode::notifier`)."""
    try:
        service = (
            node.service_builder(service_name(cell, suffix))
            .event()
            .max_notifiers(EVENT_MAX_NOTIFIERS)
            .max_listeners(EVENT_MAX_LISTENERS)
            .open_or_create_with_attributes(contract_verifier())
        )
        return service.notifier_builder().create()
    except Exception as e:
        raise open_error(f"{cell}/{suffix} (event)", e) from e


def copy_payload(sample, cls):
    """A copy of a received fixed-size payload, so the sample can be released at once."""
    return cls.from_buffer_copy(ctypes.string_at(sample.payload_ptr, ctypes.sizeof(cls)))
