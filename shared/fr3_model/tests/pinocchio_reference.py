#!/usr/bin/env python3
"""Pinocchio reference values for tests/pinocchio_reference.rs.

Usage: pinocchio_reference.py FR3_URDF < samples.json > reference.json

stdin:  {"samples": [{"q": [7], "dq": [7], "ddq": [7]}, ...]}
stdout: {"inertias": [...], "samples": [{...per-sample quantities...}, ...]}

Everything is computed from the URDF and franka_hand_inertials.yaml (next to it)
with Pinocchio alone, so the Rust crate is checked against an independent model.
Exit status 3 means Pinocchio is not importable (the Rust test decides whether
that is a skip or a failure).
"""

import json
import math
import os
import sys

try:
    import numpy as np
    import pinocchio as pin
except ImportError as err:  # the caller maps status 3 to skip / "pip install pin"
    print(f"pinocchio not importable: {err}", file=sys.stderr)
    sys.exit(3)

# franka_hand.xacro / franka_hand_arguments.xacro geometry (not part of fr3.urdf).
FLANGE_TO_HAND_YAW = -math.pi / 4
HAND_TCP_Z = 0.1034
FINGER_JOINT_Z = 0.0584


def load_simple_yaml(path):
    """Nested `key: value` maps with `&anchor` / `*alias`; enough for the hand yaml
    and keeps the script free of a PyYAML dependency."""
    root, anchors = {}, {}
    stack = [(-1, root)]
    with open(path) as f:
        for raw in f:
            line = raw.split("#", 1)[0].rstrip()
            if not line.strip():
                continue
            indent = len(line) - len(line.lstrip())
            key, _, value = line.strip().partition(":")
            value = value.strip()
            while stack[-1][0] >= indent:
                stack.pop()
            parent = stack[-1][1]
            if value.startswith("*"):
                parent[key] = anchors[value[1:]]
            elif value == "" or value.startswith("&"):
                child = {}
                parent[key] = child
                stack.append((indent, child))
                if value.startswith("&"):
                    anchors[value[1:]] = child
            else:
                parent[key] = value
    return root


def yaml_inertia(entry):
    if [float(v) for v in entry["origin"]["rpy"].split()] != [0.0, 0.0, 0.0]:
        raise ValueError("rotated inertial frames are not handled")
    c = np.array([float(v) for v in entry["origin"]["xyz"].split()])
    i = {k: float(v) for k, v in entry["inertia"].items()}
    rot = np.array(
        [
            [i["xx"], i["xy"], i["xz"]],
            [i["xy"], i["yy"], i["yz"]],
            [i["xz"], i["yz"], i["zz"]],
        ]
    )
    return pin.Inertia(float(entry["mass"]), c, rot)


def rot_z(angle):
    return pin.utils.rotate("z", angle)


def main():
    urdf = sys.argv[1]
    model = pin.buildModelFromUrdf(urdf)
    assert model.nq == 7 and model.nv == 7, "expected the 7-joint arm"
    flange = model.getFrameId("link8")
    link7 = model.frames[flange].parentJoint
    flange_in_link7 = model.frames[flange].placement
    hand_in_link7 = flange_in_link7 * pin.SE3(rot_z(FLANGE_TO_HAND_YAW), np.zeros(3))
    tcp_in_link7 = hand_in_link7 * pin.SE3(np.eye(3), np.array([0.0, 0.0, HAND_TCP_Z]))
    tcp = model.addFrame(pin.Frame("tcp", link7, flange, tcp_in_link7, pin.FrameType.OP_FRAME))

    # Franka Hand welded to link 7, fingers closed; the right finger frame is the left
    # one turned half a turn about the hand z axis (how the xacro draws it).
    hand_yaml = load_simple_yaml(os.path.join(os.path.dirname(urdf), "franka_hand_inertials.yaml"))
    finger_joint = np.array([0.0, 0.0, FINGER_JOINT_Z])
    hand_inertia = (
        yaml_inertia(hand_yaml["hand"])
        + pin.SE3(np.eye(3), finger_joint).act(yaml_inertia(hand_yaml["leftfinger"]))
        + pin.SE3(rot_z(math.pi), finger_joint).act(yaml_inertia(hand_yaml["rightfinger"]))
    )
    model_hand = model.copy()
    model_hand.inertias[link7] = model.inertias[link7] + hand_in_link7.act(hand_inertia)

    data = model.createData()
    data_hand = model_hand.createData()
    request = json.load(sys.stdin)
    out = []
    for s in request["samples"]:
        q, dq, ddq = (np.array(s[k], dtype=float) for k in ("q", "dq", "ddq"))
        r = {}
        r["rnea"] = pin.rnea(model, data, q, dq, ddq).tolist()
        r["gravity"] = pin.computeGeneralizedGravity(model, data, q).tolist()
        # crba fills only the upper triangle.
        m = pin.crba(model, data, q)
        r["mass_matrix"] = (np.triu(m) + np.triu(m, 1).T).tolist()
        r["coriolis"] = (pin.nonLinearEffects(model, data, q, dq) - pin.computeGeneralizedGravity(model, data, q)).tolist()
        r["coriolis_matrix"] = pin.computeCoriolisMatrix(model, data, q, dq).tolist()

        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        r["links"] = [data.oMi[j].homogeneous.tolist() for j in range(1, 8)]
        r["flange_pose"] = data.oMf[flange].homogeneous.tolist()
        r["tcp_pose"] = data.oMf[tcp].homogeneous.tolist()
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        r["flange_jacobian"] = pin.getFrameJacobian(model, data, flange, world).tolist()
        r["tcp_jacobian"] = pin.getFrameJacobian(model, data, tcp, world).tolist()

        r["hand_rnea"] = pin.rnea(model_hand, data_hand, q, dq, ddq).tolist()
        r["hand_gravity"] = pin.computeGeneralizedGravity(model_hand, data_hand, q).tolist()
        mh = pin.crba(model_hand, data_hand, q)
        r["hand_mass_matrix"] = (np.triu(mh) + np.triu(mh, 1).T).tolist()
        out.append(r)

    inertias = [
        {
            "mass": model.inertias[j].mass,
            "com": model.inertias[j].lever.tolist(),
            "inertia": model.inertias[j].inertia.tolist(),
        }
        for j in range(1, 8)
    ]
    json.dump({"pinocchio": pin.__version__, "inertias": inertias, "samples": out}, sys.stdout)


if __name__ == "__main__":
    main()
