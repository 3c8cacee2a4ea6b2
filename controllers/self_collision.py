"""ARI's self-collision check: do joint configurations keep the forearms and hands clear of the torso, the
head and each other?

The pairs are those the model lets collide (ari.xml: collision bit 2; forearm and finger geoms against
torso, head and the other arm's forearm and fingers). The trajectory controllers plan only motions whose
sampled configurations pass this check, so targets are kept out of self-collision instead of letting the
physics resolve it (which pushes joints past their velocity limits and fingers past their range).
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np

from ari_twin.sim.robot import AriIndex

SELF_COLLISION_BIT = 2  # ari.xml: contype 3 (limbs) meets conaffinity 2 (torso, head, limbs)
CLEARANCE_M = 0.02  # configurations closer than this count as colliding (covers tracking error)
_PARALLEL_M = 1e-9  # pairs this close have no normal to move along


class SelfCollision:
    """Checks configurations (N, J) of the named joints against the live state of everything else.

    `clear(q)` copies the simulation's current positions into a scratch MjData, sets the named joints
    (and the finger joints coupled to the hand joints by the model's equality constraints) and measures
    the distance of every self-collision pair whose bounding spheres come within the clearance.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        live: mujoco.MjData,
        index: AriIndex,
        joint_names: tuple[str, ...],
        clearance_m: float = CLEARANCE_M,
    ) -> None:
        self.model, self.live = model, live
        self.scratch = mujoco.MjData(model)
        self.clearance_m = clearance_m
        joint_ids = [model.joint(index.prefix + name).id for name in joint_names]
        self._qpos_adr = model.jnt_qposadr[joint_ids]
        self._dof_adr = model.jnt_dofadr[joint_ids]
        self._couplings = _joint_couplings(model, joint_ids)
        robot_bodies = _subtree(model, index.root_body)
        robot_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in robot_bodies]
        limbs = [g for g in robot_geoms if model.geom_contype[g] & SELF_COLLISION_BIT]
        partners = [g for g in robot_geoms if model.geom_conaffinity[g] & SELF_COLLISION_BIT]
        pairs = {
            (min(a, b), max(a, b)) for a, b in itertools.product(limbs, partners) if a != b and _may_touch(model, a, b)
        }
        self._pairs = np.array(sorted(pairs), dtype=int).reshape(-1, 2)
        self._reach_squared = (model.geom_rbound[self._pairs].sum(axis=1) + clearance_m) ** 2  # (P,) [m^2]
        self.checked = 0  # configurations checked so far

    def clear(self, q: np.ndarray) -> bool:
        """True if every configuration q (N, J) or (J,) [rad] keeps all self-collision pairs apart."""
        m, d = self.model, self.scratch
        d.qpos[:] = self.live.qpos
        for row in np.atleast_2d(q):
            self.checked += 1
            self._pose(row)
            for a, b in self._near_pairs(self._reach_squared):
                if mujoco.mj_geomDistance(m, d, a, b, self.clearance_m, None) < self.clearance_m:
                    return False
        return True

    def clearances(self, q: np.ndarray, within_m: float) -> tuple[np.ndarray, np.ndarray]:
        """The signed distances (P,) [m] of the pairs closer than within_m at configuration q (J,) [rad]
        (negative: penetrating), and their gradients (P, J) [m/rad] with respect to the named joints (the
        coupled fingers held where they are)."""
        m, d = self.model, self.scratch
        d.qpos[:] = self.live.qpos
        self._pose(np.asarray(q, float))
        mujoco.mj_comPos(m, d)  # for the Jacobians
        reach_squared = (m.geom_rbound[self._pairs].sum(axis=1) + within_m) ** 2
        fromto, jacobian_a, jacobian_b = np.zeros(6), np.zeros((3, m.nv)), np.zeros((3, m.nv))
        distances, gradients = [], []
        for a, b in self._near_pairs(reach_squared):
            distance = mujoco.mj_geomDistance(m, d, a, b, within_m, fromto)
            if distance >= within_m or abs(distance) < _PARALLEL_M:
                continue
            normal = (fromto[3:] - fromto[:3]) / distance  # from a toward b, for touching and penetrating pairs
            mujoco.mj_jac(m, d, jacobian_a, None, fromto[:3], m.geom_bodyid[a])
            mujoco.mj_jac(m, d, jacobian_b, None, fromto[3:], m.geom_bodyid[b])
            distances.append(distance)
            gradients.append(normal @ (jacobian_b - jacobian_a)[:, self._dof_adr])
        return np.array(distances), np.array(gradients).reshape(-1, len(self._dof_adr))

    def _pose(self, q: np.ndarray) -> None:
        """Set the named joints (and the fingers coupled to them) in the scratch data; its kinematics."""
        d = self.scratch
        d.qpos[self._qpos_adr] = q
        for follower, leader, (c0, c1, c2, c3, c4) in self._couplings:
            x = float(d.qpos[leader])
            d.qpos[follower] = c0 + x * (c1 + x * (c2 + x * (c3 + x * c4)))  # Horner: np.polyval is slow here
        mujoco.mj_kinematics(self.model, d)

    def _near_pairs(self, reach_squared: np.ndarray) -> np.ndarray:
        """The pairs (N, 2) whose geom centres are within reach (P,) [m^2] of each other in the scratch data."""
        between = self.scratch.geom_xpos[self._pairs[:, 0]] - self.scratch.geom_xpos[self._pairs[:, 1]]  # (P, 3)
        return self._pairs[np.einsum("ij,ij->i", between, between) < reach_squared]


def _subtree(model: mujoco.MjModel, root: int) -> set[int]:
    """Ids of `root` and every body below it."""
    bodies = {root}
    for body in range(root + 1, model.nbody):
        if model.body_parentid[body] in bodies:
            bodies.add(body)
    return bodies


def _may_touch(model: mujoco.MjModel, a: int, b: int) -> bool:
    """Whether MuJoCo would test geoms a and b for contact: other bodies, not parent and child, not excluded."""
    body_a, body_b = model.geom_bodyid[a], model.geom_bodyid[b]
    if body_a == body_b or model.body_parentid[body_a] == body_b or model.body_parentid[body_b] == body_a:
        return False
    # MuJoCo's exclude signature: body1 << 16 | body2 (MuJoCo 3: ids themselves; tests/controllers checks it)
    signatures = {(int(x) << 16) | int(y) for x, y in ((body_a, body_b), (body_b, body_a))}
    return not signatures & {int(s) for s in model.exclude_signature}


def _joint_couplings(model: mujoco.MjModel, joint_ids: list[int]) -> list[tuple[int, int, tuple[float, ...]]]:
    """(follower qpos address, leader qpos address, polynomial coefficients c0..c4) of the model's joint
    equalities whose leader is one of `joint_ids`: q_follower = c0 + c1 q_leader + ... + c4 q_leader^4."""
    couplings = []
    for e in range(model.neq):
        if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT and model.eq_obj2id[e] in joint_ids:
            follower, leader = model.jnt_qposadr[model.eq_obj1id[e]], model.jnt_qposadr[model.eq_obj2id[e]]
            couplings.append((int(follower), int(leader), tuple(float(c) for c in model.eq_data[e, :5])))
    return couplings
