"""Global seeding of each arm: leave a limit corner or a wrong branch that a local IK cannot leave (issue #11).

A local IK warm-started from the previous frame follows one branch of the 7-DoF arm's inverse kinematics; when
the target moves where that branch runs into the joint limits (an arm raised toward or above the head) it stays
pinned in the corner while another branch reaches the target. Per arm and frame, after the frame's IK:

1. **Trigger**: the arm's worst shoulder-relative error ``ε = max_{j∈{elbow, wrist}} ‖(p_j − p_s) − (p*_j − p*_s)‖``
   exceeds ``error_threshold`` while ``pinned_joints`` of its joints lie within ``limit_margin`` of a bound: the
   corner a local IK cannot leave. (Triggering on the error alone, searched on every far-off frame, measured
   worse: seeds that win on the frame's cost then drag the base and torso along on the CMU cartwheel and the squat.)
2. **Search**: a fixed library of ``library_size`` joint-box samples ``q_k`` (drawn once, seeded) with their FK in
   the frame of the joint the arm hangs from (elbow and wrist relative to the shoulder, ``d_k``) is ranked by
   ``max_j ‖d_{k,j} − R_bᵀ (p*_j − p*_s)‖`` (no FK per frame); the ``candidates`` best are refined by an arm-only
   IK (the arm's tasks at their stage-2 weights, targets moved to the robot's shoulder, joint limits only; with the
   arm pass's yielded orientation weights and stopping rule instead, the cartwheel 05_06's one search won at frame 74
   and its transition raised the worst-side wrist / elbow max 0.34 / 0.42 → 0.62 / 0.56 m, no other clip changed)
   and scored
   ``c = ε(q) + continuity · ‖q_arm − q_arm,prev‖``; one that ends pinned is another corner and is dropped.
   A candidate with ``c < ε_current − min_gain`` wins and
   becomes the arm's *goal*; the arm is not searched again for ``cooldown`` frames after a search that found
   nothing better, or after a goal is reached.
3. **Transition**: while a goal is held, it is refined from itself every frame (it follows the targets), and the
   arm moves toward it no faster than the frame velocity bound, its joints together along the straight line
   (:meth:`~r1opt.qp.VelocityLimit.toward`),
   so a branch change is a motion the robot can drive, not a one-frame jump; the goal is released once reached,
   or when the local solution is as good. Meanwhile the arm's tasks leave the frame's task tables
   (:meth:`ArmSeeder.moving_links`), so the base and torso do not turn to chase the arm's transition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.kinematics import RobotModel
from r1opt.qp import ConfigurationLimit, FrameTask, IKSolver, VelocityLimit, coordinate_mask
from r1opt.qp.config import QPConfig
from r1opt.retarget.config import SeedingConfig

_LIBRARY_SEED = 20261221


@dataclass(frozen=True)
class ArmChain:
    """One arm: its joints, the links of its shoulder, elbow and wrist tasks, and where they sit in the targets."""

    joints: tuple[str, ...]
    links: tuple[str, str, str]  # shoulder, elbow, wrist
    target_columns: tuple[int, int, int]  # their columns in the frame's targets


@dataclass
class _ArmState:
    """Per-clip state of one arm: the goal of a branch change in progress, and the search cooldown."""

    goal: np.ndarray | None = None
    cooldown: int = 0


class ArmSeeder:
    """Arm seeding of the module docstring, for the arms of one robot; :meth:`reset` before each clip."""

    def __init__(self, robot: RobotModel, chains: list[ArmChain], weights: dict[str, tuple[float, float]],
                 config: SeedingConfig, qp: QPConfig):
        self.robot, self.chains, self.config = robot, chains, config
        self.columns = [np.flatnonzero(coordinate_mask(robot, chain.joints)) for chain in chains]
        self.masks = [coordinate_mask(robot, chain.joints) for chain in chains]
        self.lower, self.upper = robot.position_limits()
        margin = config.limit_margin
        # per arm: (its joints' indices, their lower + margin, upper − margin) as plain lists (_pinned runs every frame)
        self._pinned_bounds = [(cols.tolist(), (self.lower[cols] + margin).tolist(),
                                (self.upper[cols] - margin).tolist()) for cols in self.columns]
        self.solver = IKSolver(robot, qp, limits=[ConfigurationLimit(robot, qp.limit_gain)])
        self.tasks = [[FrameTask(link, *weights[link]) for link in chain.links] for chain in chains]
        self._base_joint = [robot.model.parents[robot.model.getJointId(chain.joints[0])] for chain in chains]
        self.libraries = [self._library(k) for k in range(len(chains))]
        self.states = [_ArmState() for _ in chains]

    def reset(self) -> None:
        self.states = [_ArmState() for _ in self.chains]

    def moving_links(self) -> frozenset[str]:
        """The task links of the arms on their way to a seeded goal (their tasks leave the frame's tables)."""
        return frozenset(link for chain, state in zip(self.chains, self.states) if state.goal is not None
                         for link in chain.links)

    def _library(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Samples (N, 7) of arm ``k``'s joint box and their elbow / wrist offsets from the shoulder (N, 2, 3) in
        the frame of the joint the arm hangs from (independent of the base and torso)."""
        cols = self.columns[k]
        rng = np.random.default_rng(_LIBRARY_SEED + k)
        samples = rng.uniform(self.lower[cols], self.upper[cols], (self.config.library_size, len(cols)))
        q = self.robot.neutral()
        offsets = np.empty((len(samples), 2, 3))
        for n, sample in enumerate(samples):
            q[cols] = sample
            self.robot.update(q)
            offsets[n] = self._local_offsets(k)
        return samples, offsets

    def _local_offsets(self, k: int) -> np.ndarray:
        """(2, 3) elbow and wrist minus shoulder, in the arm's base joint frame, at the last ``robot.update``."""
        shoulder, elbow, wrist = (self.robot.frame_placement(link).translation for link in self.chains[k].links)
        rotation = self.robot.data.oMi[self._base_joint[k]].rotation
        return np.stack([elbow - shoulder, wrist - shoulder]) @ rotation

    def _target_offsets(self, k: int, positions: np.ndarray) -> np.ndarray:
        """(2, 3) the targets' elbow and wrist minus shoulder (world frame) of one frame's target ``positions``."""
        s, e, w = self.chains[k].target_columns
        return np.stack([positions[e] - positions[s], positions[w] - positions[s]])

    def arm_error(self, k: int, q: np.ndarray, positions: np.ndarray) -> float:
        """Worst shoulder-relative position error ``ε`` of arm ``k`` at ``q`` (updates the robot's kinematics)."""
        self.robot.update(q)
        shoulder, elbow, wrist = (self.robot.frame_placement(link).translation for link in self.chains[k].links)
        reached = np.stack([elbow - shoulder, wrist - shoulder])
        return float(np.linalg.norm(reached - self._target_offsets(k, positions), axis=1).max())

    def _refine(self, k: int, q: np.ndarray, positions: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """Arm-only IK from ``q`` on arm ``k``'s tasks with the targets moved to the robot's shoulder."""
        self.robot.update(q)
        chain = self.chains[k]
        shift = self.robot.frame_placement(chain.links[0]).translation - positions[chain.target_columns[0]]
        for task, column in zip(self.tasks[k], chain.target_columns):
            task.set_target_arrays(rotations[column], positions[column] + shift)
        for _ in range(self.config.refine_rounds):
            result = self.solver.solve(q, [self.tasks[k]], free=self.masks[k])
            q = result.q
            if result.converged:
                break
        return q

    def _pinned(self, k: int, q: np.ndarray) -> bool:
        """Arm ``k`` has ``pinned_joints`` joints within ``limit_margin`` of a bound (no FK: this runs every frame)."""
        columns, low, high = self._pinned_bounds[k]
        joints = q.take(columns).tolist()
        return sum(v <= a or v >= b for v, a, b in zip(joints, low, high)) >= self.config.pinned_joints

    def _search(self, k: int, q: np.ndarray, previous: np.ndarray, positions: np.ndarray,
                rotations: np.ndarray, error: float) -> np.ndarray | None:
        """The winning refined candidate of arm ``k`` (a full configuration), or None."""
        samples, offsets = self.libraries[k]
        self.robot.update(q)
        local_targets = self._target_offsets(k, positions) @ self.robot.data.oMi[self._base_joint[k]].rotation
        rank = np.linalg.norm(offsets - local_targets, axis=2).max(axis=1)
        cols, best, best_cost = self.columns[k], None, error - self.config.min_gain
        for n in np.argsort(rank)[: self.config.candidates]:
            candidate = q.copy()
            candidate[cols] = samples[n]
            candidate = self._refine(k, candidate, positions, rotations)
            if self._pinned(k, candidate):
                continue  # another limit corner
            cost = self.arm_error(k, candidate, positions) + self.config.continuity * float(
                np.linalg.norm(candidate[cols] - previous[cols]))
            if cost < best_cost:
                best, best_cost = candidate, cost
        return best

    def apply(self, q: np.ndarray, positions: np.ndarray, rotations: np.ndarray, rate_limit: VelocityLimit) -> int:
        """Seed the arms of ``q`` (the frame's IK solution, changed in place) against one frame's targets
        (positions (L, 3), rotation matrices (L, 3, 3)); ``rate_limit.anchor`` is the previous frame's solution
        (None on the first frame: a goal is taken at once). Returns how many arms a seed won on this frame."""
        previous = q if rate_limit.anchor is None else rate_limit.anchor
        won = 0
        for k, state in enumerate(self.states):
            cols = self.columns[k]
            if state.goal is not None:
                state.goal = self._refine(k, state.goal, positions, rotations)
                if self.arm_error(k, state.goal, positions) >= self.arm_error(k, q, positions):
                    state.goal = None  # the local solution has caught up
            elif state.cooldown > 0:
                state.cooldown -= 1
            elif self._pinned(k, q):  # (cheap: no FK) then the error
                error = self.arm_error(k, q, positions)
                if error > self.config.error_threshold:
                    state.goal = self._search(k, q, previous, positions, rotations, error)
                    won += state.goal is not None
                    state.cooldown = self.config.cooldown if state.goal is None else 0
            if state.goal is not None:
                q[cols] = rate_limit.toward(previous, state.goal, cols)[cols]
                if np.array_equal(q[cols], state.goal[cols]):
                    state.goal, state.cooldown = None, self.config.cooldown  # reached: the local IK goes on from here
        return won
