"""Robot-specific bits: the Franka Panda from pybullet_data (arm, parallel gripper, wrist sensor joint).

Everything that knows joint indices, link names or home configurations lives here; the world and the
skills talk to :class:`RobotArm`'s generic methods. The end-effector frame is the Panda's
``panda_grasptarget`` link between the fingertips; its z axis points out of the hand (down in a top grasp)
and the fingers close along its y axis (world y at yaw 0, the convention of DESIGN.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from brickcraft.atomic import atomic_save
from brickcraft.sim.geometry import PAD_THICKNESS_M, PAD_WIDTH_M


@dataclass(frozen=True)
class RobotSpec:
    """Model-specific constants of an arm with a parallel gripper."""

    urdf: str
    arm_joints: tuple[int, ...]
    finger_joints: tuple[int, ...]
    ee_link: int
    ft_joint: int
    hand_links: tuple[int, ...]
    home_q: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    arm_force_n: tuple[float, ...]
    finger_force_n: float
    max_opening_m: float
    finger_speed_mps: float = 0.05
    #: Inner pad face offset from a finger joint's origin along its closing axis (pad gap = sum(q) + 2 x this).
    pad_offset_m: float = 0.0
    #: Finger extension length (0: the stock fingers); see :func:`long_finger_urdf`.
    finger_extension_m: float = 0.0
    #: Extra z offset of the hand's +z axis yaw: rotation of the fingers' closing axis about the tool axis.
    tool_yaw_offset_rad: float = 0.0
    #: Camera mount on the hand link: position in the EE frame and view distance.
    wrist_cam_offset_m: tuple[float, float, float] = (0.06, 0.0, -0.10)


PANDA = RobotSpec(
    urdf="franka_panda/panda.urdf",
    arm_joints=(0, 1, 2, 3, 4, 5, 6),
    finger_joints=(9, 10),
    ee_link=11,
    ft_joint=8,
    hand_links=(8, 9, 10, 11),
    home_q=(0.0, -0.25, 0.0, -2.2, 0.0, 1.95, math.pi / 4),
    lower=(-2.9671, -1.8326, -2.9671, -3.1416, -2.9671, -0.0873, -2.9671),
    upper=(2.9671, 1.8326, 2.9671, 0.0, 2.9671, 3.8223, 2.9671),
    arm_force_n=(87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0),
    finger_force_n=40.0,
    max_opening_m=0.08,
)

#: Collision group bit of the robot's links; rays with mask ``SCENE_RAY_MASK`` ignore the arm.
ROBOT_RAY_GROUP = 4
SCENE_RAY_MASK = 0x3

#: The Panda with 40 mm finger extensions (pads reaching further below the hand, like the paper's Robotiq
#: 2F-85's longer fingers) so the hand clears neighbouring towers when placing beside or on a lower brick.
PANDA_LONG = replace(PANDA, urdf="", pad_offset_m=-0.0045, finger_extension_m=0.04)

ROBOTS: dict[str, RobotSpec] = {"panda": PANDA, "panda_long": PANDA_LONG}


def robot_urdf(spec: RobotSpec, visual: str = "full") -> str:
    """The URDF to load for ``spec``: the stock file, or a generated copy (cached, written atomically) with
    finger extensions (``spec.finger_extension_m`` > 0, see :func:`long_finger_urdf`) and / or low-poly visual
    meshes (``visual="lowpoly"``: :mod:`brickcraft.sim.lowpoly`; collision meshes are never changed)."""
    if visual not in ("full", "lowpoly"):
        raise ValueError(f"robot visual must be 'full' or 'lowpoly', got {visual!r}")
    if spec.urdf and visual == "full":
        return spec.urdf
    return long_finger_urdf(spec.finger_extension_m, spec.pad_offset_m, lowpoly=visual == "lowpoly")


def long_finger_urdf(extension_m: float, pad_offset_m: float, lowpoly: bool = False) -> str:
    """A copy of pybullet_data's Panda URDF whose fingers carry box extensions of ``extension_m`` below the
    stock fingertips (inner pad face at ``pad_offset_m`` from the joint axis; none with ``extension_m`` 0) and
    whose grasp target moves down with them; with ``lowpoly`` the visual meshes are decimated copies. Written
    once to the mesh cache folder, atomically; mesh paths made absolute."""
    import copy
    import os
    import xml.etree.ElementTree as ET

    import pybullet_data

    from brickcraft.sim.lowpoly import LOWPOLY_VERSION, lowpoly_meshes
    from brickcraft.sim.meshes import cache_dir

    suffix = f"_lowpoly{LOWPOLY_VERSION}" if lowpoly else ""
    path = cache_dir() / f"panda_long_{int(round(extension_m * 1000))}mm_{int(round(-pad_offset_m * 1e4))}{suffix}.urdf"
    if path.exists():
        return str(path)
    src = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")
    root = ET.parse(src).getroot()
    base = os.path.join(pybullet_data.getDataPath(), "franka_panda") + os.sep
    for mesh in root.iter("mesh"):
        mesh.set("filename", mesh.get("filename").replace("package://", base))
    if lowpoly:  # one <visual> per colour of each stock visual mesh, decimated
        for link in root.iter("link"):
            for vis in list(link.findall("visual")):
                mesh = vis.find("geometry/mesh")
                if mesh is None or os.sep + "visual" + os.sep not in mesh.get("filename"):
                    continue
                link.remove(vis)
                for k, (fn, rgba) in enumerate(lowpoly_meshes(mesh.get("filename"))):
                    el = ET.SubElement(link, "visual")
                    if vis.find("origin") is not None:
                        el.append(copy.deepcopy(vis.find("origin")))
                    ET.SubElement(ET.SubElement(el, "geometry"), "mesh", filename=fn)
                    mat = ET.SubElement(el, "material", name=f"{link.get('name')}_lowpoly_{k}")
                    ET.SubElement(mat, "color", rgba=" ".join(f"{c:.3f}" for c in rgba))
    tip_z, thick = 0.054, PAD_THICKNESS_M  # stock fingertip below the finger joint; extension thickness
    for link in root.iter("link") if extension_m > 0 else ():
        name = link.get("name")
        if name not in ("panda_leftfinger", "panda_rightfinger"):
            continue
        # the right finger's frame is the left's mirrored about the hand's x-z plane: its pads face -y
        sign = 1.0 if name == "panda_leftfinger" else -1.0
        cy = sign * (pad_offset_m + thick / 2.0)
        for tag in ("visual", "collision"):
            el = ET.SubElement(link, tag)
            ET.SubElement(el, "origin", rpy="0 0 0", xyz=f"0 {cy:.5f} {tip_z + extension_m / 2.0 - 0.008:.5f}")
            geom = ET.SubElement(el, "geometry")
            ET.SubElement(geom, "box", size=f"{PAD_WIDTH_M} {thick:.4f} {extension_m + 0.016:.4f}")
            if tag == "visual":
                ET.SubElement(el, "material", name="panda_white")
    for joint in root.iter("joint"):
        if joint.get("name") == "panda_grasptarget_hand" and extension_m > 0:
            joint.find("origin").set("xyz", f"0 0 {0.105 + extension_m:.4f}")
    atomic_save(path, lambda tmp: ET.ElementTree(root).write(tmp))
    return str(path)


def tool_quat_xyzw(yaw_rad: float) -> np.ndarray:
    """Orientation of a top-down tool (z down) turned by ``yaw_rad`` about world z."""
    import pybullet as p

    return np.asarray(p.getQuaternionFromEuler([math.pi, 0.0, yaw_rad]))


class RobotArm:
    """A loaded arm in one PyBullet client: IK, joint targets, gripper, wrist force sensor."""

    def __init__(self, client: int, spec: RobotSpec, base_pos_m=(0.0, 0.0, 0.0), visual: str = "full") -> None:
        import pybullet as p
        import pybullet_data

        self.p = p
        self.cid = client
        self.spec = spec
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        urdf = robot_urdf(spec, visual)
        self.body = p.loadURDF(urdf, basePosition=list(base_pos_m), useFixedBase=True,
                               flags=p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT, physicsClientId=client)
        p.enableJointForceTorqueSensor(self.body, spec.ft_joint, True, physicsClientId=client)
        # own collision group so that visibility rays can look past the arm (ROBOT_RAY_GROUP)
        for link in range(-1, p.getNumJoints(self.body, physicsClientId=client)):
            p.setCollisionFilterGroupMask(self.body, link, ROBOT_RAY_GROUP, -1, physicsClientId=client)
        for j, f in zip(spec.finger_joints, (0.0, 0.0)):
            p.changeDynamics(self.body, j, lateralFriction=1.0, physicsClientId=client)
        self._ranges = [u - l for l, u in zip(spec.lower, spec.upper)]
        self.reset()

    # --- state ----------------------------------------------------------------------------------------------
    def reset(self, q=None, opening_m: float | None = None) -> None:
        """Teleport the arm to ``q`` (default home) and the gripper to ``opening_m`` (default open)."""
        p, s = self.p, self.spec
        q = s.home_q if q is None else q
        for j, v in zip(s.arm_joints, q):
            p.resetJointState(self.body, j, v, 0.0, physicsClientId=self.cid)
        half = s.max_opening_m / 2.0 if opening_m is None else opening_m / 2.0 - s.pad_offset_m
        for j in s.finger_joints:
            p.resetJointState(self.body, j, half, 0.0, physicsClientId=self.cid)
        self.q_target = np.asarray(q, dtype=float)
        self.finger_target = half
        self.frozen_opening_m = None
        self.apply_targets()

    def joint_positions(self) -> np.ndarray:
        """Arm joint angles float[7] (rad)."""
        return np.array([st[0] for st in self.p.getJointStates(self.body, self.spec.arm_joints,
                                                               physicsClientId=self.cid)])

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """EE (grasp target) world pose: (pos_m float[3], quat_xyzw float[4])."""
        st = self.p.getLinkState(self.body, self.spec.ee_link, computeForwardKinematics=True,
                                 physicsClientId=self.cid)
        return np.asarray(st[4]), np.asarray(st[5])

    def ee_yaw(self) -> float:
        """Tool yaw about world z (inverse of :func:`tool_quat_xyzw`)."""
        _, q = self.ee_pose()
        rot = np.asarray(self.p.getMatrixFromQuaternion(q)).reshape(3, 3)
        y_axis = rot[:, 1]  # fingers close along the tool y axis; at yaw 0 it is world -y
        return math.atan2(y_axis[0], -y_axis[1])

    def opening_m(self) -> float:
        """Distance between the finger pads."""
        q = sum(self.p.getJointState(self.body, j, physicsClientId=self.cid)[0] for j in self.spec.finger_joints)
        return float(q + 2 * self.spec.pad_offset_m)

    def wrist_wrench(self) -> np.ndarray:
        """Raw reaction wrench float[6] (N, N m) at the hand mount joint, in the joint frame."""
        return np.asarray(self.p.getJointState(self.body, self.spec.ft_joint, physicsClientId=self.cid)[2])

    def hand_rotation(self) -> np.ndarray:
        """World rotation float[3,3] of the hand link (the sensor frame)."""
        st = self.p.getLinkState(self.body, self.spec.ft_joint, physicsClientId=self.cid)
        return np.asarray(self.p.getMatrixFromQuaternion(st[5])).reshape(3, 3)

    # --- commands -------------------------------------------------------------------------------------------
    def solve_ik(self, pos_m, quat_xyzw) -> np.ndarray:
        """Joint angles float[7] reaching an EE pose (damped least squares with null space to home)."""
        p, s = self.p, self.spec
        q = p.calculateInverseKinematics(
            self.body, s.ee_link, list(pos_m), list(quat_xyzw), lowerLimits=list(s.lower),
            upperLimits=list(s.upper), jointRanges=self._ranges,
            restPoses=list(s.home_q), maxNumIterations=30, residualThreshold=1e-4, physicsClientId=self.cid)
        return np.asarray(q[:len(s.arm_joints)])

    def set_arm_target(self, q) -> None:
        self.q_target = np.asarray(q, dtype=float)

    def set_gripper(self, command: float) -> None:
        """Gripper command 0 = fully open .. 1 = fully closed (ignored while the fingers are frozen on a grasp)."""
        if self.frozen_opening_m is not None:
            return
        c = float(np.clip(command, 0.0, 1.0))
        self.finger_target = (1.0 - c) * self.spec.max_opening_m / 2.0

    def freeze_fingers(self, opening_m: float | None) -> None:
        """Hold the fingers at ``opening_m`` (a grasp) or, with None, follow the gripper command again."""
        self.frozen_opening_m = opening_m
        if opening_m is not None:
            self.finger_target = opening_m / 2.0 - self.spec.pad_offset_m

    def apply_targets(self) -> None:
        """Send the current joint and finger targets to the position controllers."""
        p, s = self.p, self.spec
        p.setJointMotorControlArray(self.body, s.arm_joints, p.POSITION_CONTROL,
                                    targetPositions=list(self.q_target), forces=list(s.arm_force_n),
                                    positionGains=[0.3] * len(s.arm_joints), physicsClientId=self.cid)
        for j in s.finger_joints:
            p.setJointMotorControl2(self.body, j, p.POSITION_CONTROL, targetPosition=self.finger_target,
                                    force=s.finger_force_n, positionGain=0.2, maxVelocity=s.finger_speed_mps,
                                    physicsClientId=self.cid)
