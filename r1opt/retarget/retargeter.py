"""The per-sequence retargeting algorithm (paper Algorithm 1) on the hierarchical QP layer.

Per frame t, warm-started from frame t−1 with the base moved to the root target's planar position (the
frame's largest move, and linear: 02_01 walk 5.9 → 5.3 IK iterations per frame at equal error) and the joints
extrapolated at the previous frame's velocity (:meth:`Retargeter._warm_start`):

1. targets of every task link (:mod:`r1opt.retarget.targets`, paper §6.2);
2. stage-1 then stage-2 task tables (Appendix A): frame 0 each to convergence; later frames, warm-started, at most
   ``retarget.stage1_iterations`` steps of the first table, then the second to convergence (bounded iterations);
3. where the squat gate is active (ρ_t > 0, §7): blend torso joints 1–3 toward ``q^squat_max``, update
   FK, re-root each arm chain at the folded shoulder and re-solve the arm tasks with only the arm
   joints free. Re-rooting (our reading of "prevents the arms from remaining attached to the
   pre-folding shoulder position"): with ``d = ρ (p_shoulder(q) − p*_shoulder)``, every target of the
   chain (shoulder, elbow, wrist) moves by ``d`` in the arm pass, so the elbow and wrist keep their
   shoulder-relative targets while the shoulder target follows the synthesized torso. Ours: the same pass runs
   wherever a shoulder misses its target by more than ``[retarget.reroot] start`` (ρ ramps with the miss), the
   squat's ρ_t or the shoulder's own, whichever is larger, and wherever an arm's shoulder-relative elbow / wrist
   error exceeds ``arm_start``; in it that arm's orientation weights yield to its positions as that error grows
   (:meth:`Retargeter._reroot_arms`), and only the arms that need it move. The saved ``targets`` are the targets
   as built;
4. the yaw safeguard (§6.3): torso_joint4 may differ from the human chest-relative yaw by at most
   ``max_torso_yaw``; any excess moves into the base yaw. With ``yaw.in_ik`` (default) that band is also
   torso_joint4's position bound in the frame's QPs, so the IK turns the base itself and the arms follow;
   the correction after the IK then only removes what the limit gain left. Headings are only defined
   for an upright body, so frames whose pelvis tilts more than ``squat.max_pelvis_tilt`` from vertical are left alone;
   the band is a :class:`~r1opt.qp.CoordinateBand` limit of the frame's QPs.

Between 3 and 4 (ours, issue #11): global seeding of an arm that the local IK left far off or pinned at its limits
(:mod:`r1opt.retarget.seeding`), moving to the better branch no faster than the frame velocity bound.

Every step is bounded by the joint position limits and, with ``retarget.frame_velocity_limit`` (default), by the
joint velocity limits over one frame (``|q_t − q_{t−1}| ≤ s v_max / fps``, ``s = frame_velocity_scale``: a
:class:`~r1opt.qp.VelocityLimit`
anchored at the previous frame), the torso blend and the seeded arms included: no one-frame branch switch.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from r1opt.config import Config
from r1opt.human.motion import HumanMotion
from r1opt.kinematics import IK_COORDS, LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, TORSO_JOINTS, RobotModel
from r1opt.kinematics.planar import low_pass, wrap_angle
from r1opt.qp import (
    TASK_ROWS,
    ConfigurationLimit,
    CoordinateBand,
    FrameTask,
    FrameTaskBatch,
    IKSolver,
    PostureTask,
    TaskStack,
    VelocityLimit,
    coordinate_mask,
)
from r1opt.qp.config import QPConfig
from r1opt.qp.problem import same_configuration
from r1opt.retarget.heading import heading_yaw
from r1opt.retarget.seeding import ArmChain, ArmSeeder
from r1opt.retarget.squat import SquatGate, blend_torso, pelvis_tilt
from r1opt.retarget.targets import TargetSequence, build_targets

LOG = logging.getLogger(__name__)
TORSO_BLEND = [IK_COORDS.index(j) for j in TORSO_JOINTS[:3]]  # torso_joint1..3 in the IK configuration
TORSO_YAW = IK_COORDS.index(TORSO_JOINTS[3])  # torso_joint4
BASE_YAW = IK_COORDS.index("yaw")
_ORIGIN = [0.0, 0.0, 0.0]


@dataclass
class StageTimer:
    """Accumulated wall time per named stage (seconds): ``with timer("stage"): ...``. The timer is its own context
    manager (``__call__`` names the stage): six stages a frame, and a ``contextlib`` generator costs a few µs each;
    stages do not nest."""

    seconds: dict[str, float] = field(default_factory=dict)
    _stage: str = ""
    _start: float = 0.0

    def __call__(self, stage: str) -> StageTimer:
        self._stage = stage
        return self

    def __enter__(self) -> None:
        self._start = time.perf_counter()

    def __exit__(self, *exc) -> None:
        self.seconds[self._stage] = self.seconds.get(self._stage, 0.0) + time.perf_counter() - self._start


@dataclass(frozen=True)
class RetargetResult:
    """Output of :meth:`Retargeter.run`: the sequence, its targets, gate and diagnostics."""

    fps: float
    base_pose: np.ndarray  # (T, 3) x, y, yaw
    joint_pos: np.ndarray  # (T, 18) BODY_JOINTS
    targets: TargetSequence
    gate: SquatGate
    task_errors: np.ndarray  # (T, L, 2) position (m) and orientation (rad) error per task after the frame
    iterations: np.ndarray  # (T,) IK iterations over all passes of the frame
    fallbacks: np.ndarray  # (T,) QPs that failed and fell back to a damped step
    yaw_corrections: np.ndarray  # (T,) rad moved from torso_joint4 into the base yaw
    seeded_arms: np.ndarray  # (T,) arms whose global seed won on the frame (:mod:`r1opt.retarget.seeding`)
    timings: dict[str, float]  # seconds per stage

    @property
    def num_frames(self) -> int:
        return self.base_pose.shape[0]


@dataclass
class _Clip:
    """What one run of :meth:`Retargeter.run` works on: the clip's targets, gate and yaw, the frame's limits and
    solver, and the per-frame outputs it fills."""

    targets: TargetSequence
    gate: SquatGate
    chest_yaw: np.ndarray  # (T,)
    guarded: np.ndarray  # (T,) bool: frames the yaw safeguard acts on
    rate_limit: VelocityLimit  # anchored at the previous frame when retarget.frame_velocity_limit
    yaw_band: CoordinateBand
    solver: IKSolver
    arm_solver: IKSolver  # the same limits, at most [retarget.reroot] iterations steps a frame
    table_stack: TaskStack  # the solver's stack of the task tables' levels
    arm_stacks: dict[frozenset[str], TaskStack]  # the arm solver's stack of each arm pass's level
    qs: np.ndarray  # (T, nq)
    task_errors: np.ndarray
    iterations: np.ndarray
    fallbacks: np.ndarray
    yaw_moved: np.ndarray
    seeded: np.ndarray

    @property
    def num_frames(self) -> int:
        return len(self.qs)


def _levels(tasks: dict[str, FrameTask], cfg: Config) -> list[list[FrameTask]]:
    """Task lists by priority level (level 1 first); weighted mode merges them into one QP."""
    priorities = sorted({t.priority for t in cfg.retarget.tasks})
    return [[tasks[t.link] for t in cfg.retarget.tasks if t.priority == p] for p in priorities]


def chest_relative_yaw(motion: HumanMotion) -> np.ndarray:
    """(T,) heading of spine3 relative to the pelvis's (:func:`r1opt.retarget.heading.heading_yaw`), in [−π, π)."""
    def yaw(joint: str) -> np.ndarray:
        return heading_yaw(motion.rotation_matrices[:, motion.index(joint)])
    return wrap_angle(yaw("spine3") - yaw("pelvis"))


class Retargeter:
    """Retarget clips onto the R1 Pro with one config; QP workspaces persist across frames."""

    def __init__(self, cfg: Config, qp: QPConfig | None = None):
        self.cfg = cfg
        self.qp = qp or cfg.qp
        self.robot = RobotModel.ik(cfg.robot.urdf)
        self.tasks = {t.link: FrameTask(t.link, *t.stage1) for t in cfg.retarget.tasks}
        self._stage_weights = {stage: stage_weights(cfg, stage) for stage in ("stage1", "stage2")}
        self._stage_rows = {stage: [FrameTask(t.link, *w).weights for t, w in zip(cfg.retarget.tasks, weights)]
                            for stage, weights in self._stage_weights.items()}
        self.posture, self._posture_pull = _posture_task(self.robot, cfg)
        self.levels = _levels(self.tasks, cfg)
        self.levels[-1].append(self.posture)
        self.arm_chains = arm_chains(cfg)
        self.arm_passes = _arm_passes(self.robot, self.tasks, self.arm_chains)
        self._arm_frames = [[self.robot.frame_id(link) for link in chain] for chain in self.arm_chains.values()]
        self.lower, self.upper = self.robot.position_limits()
        # one throwaway solve loads the compiled QP kernels (once per process, ~0.5 s from numba's disk
        # cache) here rather than inside the first clip's timings
        IKSolver(self.robot, self.qp).solve(self.robot.neutral(), self.levels)
        levels, free = self.arm_passes[frozenset(self.arm_chains)]  # the arm pass's weighted-progress kernel too
        IKSolver(self.robot, self._arm_qp()).solve(self.robot.neutral(), levels, free=free)
        self._torso_yaw_range = (float(self.lower[TORSO_YAW]), float(self.upper[TORSO_YAW]))
        links = [t.link for t in cfg.retarget.tasks]  # the order of the targets' links
        self._columns = {link: k for k, link in enumerate(links)}  # link -> its column in the targets
        self._arm_columns = [[self._columns[link] for link in chain] for chain in self.arm_chains.values()]
        self._link_order: dict[tuple[str, ...], list[int]] = {}  # a solve's task order -> index of each target link
        self._arm_rows: dict[tuple[str, ...], np.ndarray] = {}  # a solve's task order -> its arm position rows
        self._target_tasks: dict[tuple[str, ...], list[FrameTask]] = {}  # the targets' links -> their tasks
        self._arm_pass_columns: dict[tuple[str, ...], list[int]] = {}  # an arm pass's task order -> target columns
        self._error_batch = FrameTaskBatch([FrameTask(link, 1.0, 1.0) for link in links], self.robot.nv)
        self._error_rows = (np.zeros(TASK_ROWS * len(links)), np.zeros((TASK_ROWS * len(links), self.robot.nv)))
        stage2 = dict(zip(links, self._stage_weights["stage2"]))
        arms = _seeded_arms(self.arm_chains, links)
        self.seeder = ArmSeeder(self.robot, arms, stage2, cfg.retarget.seeding, self.qp) \
            if cfg.retarget.seeding.enabled else None
        self.timer = StageTimer()

    def initial_configuration(self, targets: TargetSequence) -> np.ndarray:
        """Neutral body, base at the first root target's planar position and heading."""
        q = self.robot.neutral()
        root = targets.link_names.index(self.cfg.retarget.tasks[0].link)
        q[:2] = targets.positions[0, root, :2]
        q[BASE_YAW] = heading_yaw(targets.rotations[0, root])
        return q

    def _set_targets(self, targets: TargetSequence, t: int) -> None:
        tasks = self._target_tasks.get(targets.link_names)
        if tasks is None:
            tasks = self._target_tasks[targets.link_names] = [self.tasks[link] for link in targets.link_names]
        for task, rotation, position in zip(tasks, targets.rotations[t], targets.positions[t]):
            task.set_target_arrays(rotation, position)

    def _set_stage(self, stage: str, muted: frozenset[str] = frozenset()) -> None:
        """Weights of one task table (:func:`stage_weights`, as row weights checked once by ``FrameTask``); the
        ``muted`` links' tasks get weight 0."""
        for task, rows in zip(self.tasks.values(), self._stage_rows[stage]):
            task.weights[:] = 0.0 if task.frame in muted else rows

    def _solve_tables(self, clip: _Clip, q: np.ndarray, first: bool,
                      muted: frozenset[str] = frozenset()) -> tuple[np.ndarray, list]:
        """Stage-1 then stage-2 task tables; the tasks of an arm on its way to a seeded branch are ``muted`` (the base
        and torso must not chase its transition). Frame 0 (from the neutral pose): each table up to
        ``first_frame_rounds`` solve calls until converged. Later frames, warm-started: at most
        ``retarget.stage1_iterations`` steps of the first table, then the second to convergence (1 step instead of
        converging both: demo 4.3 → 3.5, 01_03 7.3 → 6.2 iterations a frame; task error within 0.5 %, lower on
        01_03 and the bend)."""
        cfg, results = self.cfg.retarget, []
        for stage in ("stage1", "stage2"):
            with self.timer(f"ik_{stage}"):
                self._set_stage(stage, muted)
                cap = cfg.stage1_iterations if stage == "stage1" and not first else None
                for _ in range(cfg.first_frame_rounds if first else 1):
                    results.append(clip.solver.solve(q, clip.table_stack, max_iterations=cap))
                    q = results[-1].q
                    if results[-1].converged:
                        break
        return q, results

    def _substitute_torso(self, clip: _Clip, q: np.ndarray, t: int) -> np.ndarray:
        """Blend torso joints 1–3 toward the squat posture by the gate's ρ_t (paper §7.3), the three moving together
        within the frame's velocity bound (:meth:`~r1opt.qp.VelocityLimit.toward`: each clipped alone, the first to
        arrive leaned the column forward and the demo reference's COM left the support polygon by up to 4.0 cm on
        34 frames; together, 0.6 cm on 12)."""
        squat_posture = np.asarray(self.cfg.retarget.squat.torso_posture)
        target = q.copy()
        target[TORSO_BLEND] = blend_torso(q[TORSO_BLEND], clip.gate.override[t], squat_posture)
        return np.clip(clip.rate_limit.toward(q, target, TORSO_BLEND), self.lower, self.upper)

    def _arm_state(self, clip: _Clip, t: int, body) -> tuple[dict[str, float], dict[str, float]]:
        """Per arm chain root: the re-rooting weight ``ρ_c = max(ρ_t, clip((‖p_s(q) − p*_s‖ − d_0) / d_r, 0, 1))`` —
        the squat gate's, or the shoulder's own miss (``[retarget.reroot]``: a shoulder the torso cannot bring to its
        target) — and the chain's worst shoulder-relative error ``e_c = max_j ‖(p_j − p*_j) − (p_s − p*_s)‖`` over
        its elbow and wrist (the paper's §11.2 measure; 0 with ``reroot.enabled`` false, as is the shoulder's own
        term). From the position residuals ``p − p*`` of the table solve ``body`` at the frame's ``q``, or by FK (the
        last ``robot.update``) when ``body`` is None (the torso blend moved ``q``)."""
        cfg, rho = self.cfg.retarget.reroot, float(clip.gate.override[t])
        if not cfg.enabled:
            return dict.fromkeys(self.arm_chains, rho), dict.fromkeys(self.arm_chains, 0.0)
        if body is None:
            reached = self.robot.placement_rows()[self._arm_frames, 9:]  # (C, 3, 3) the links' positions
            miss = reached - clip.targets.positions[t, self._arm_columns]  # (C, 3, 3)
        else:
            miss = body.errors.residual[body.errors.frame_rows[self._arm_position_rows(body.task_names)]]  # (C, 3, 3)
        weights, chains = {}, {}
        for root, (shoulder, *links) in zip(self.arm_chains, miss.tolist()):
            weights[root] = max(rho, _ramp(_distance(shoulder, _ORIGIN), cfg.start, cfg.ramp))
            chains[root] = max(_distance(link, shoulder) for link in links)
        return weights, chains

    def _arm_position_rows(self, task_names: tuple[str, ...]) -> np.ndarray:
        """(C, 3, 3) rows of a solve's frame-task residuals (6 a task, position first) that hold the position
        residuals ``p − p*`` of each arm chain's links, cached per task order."""
        rows = self._arm_rows.get(task_names)
        if rows is None:
            order = self._order(task_names)
            rows = self._arm_rows[task_names] = np.array(
                [[TASK_ROWS * order[column] + np.arange(3) for column in chain] for chain in self._arm_columns])
        return rows

    def _reroot_arms(self, clip: _Clip, q: np.ndarray, t: int, weights: dict[str, float], misses: dict[str, float],
                     roots: frozenset[str]):
        """Re-solve the tasks of the arm chains ``roots`` with only their joints free, each chain's targets moved by
        ``ρ_c (p_s(q) − p*_s)`` (paper §7.3, and every frame a shoulder misses): the chain keeps its shoulder-relative
        geometry, which the elbow / wrist metrics measure, while its root follows the robot's shoulder.

        Ours: the chain's orientation weights yield to its positions as its shoulder-relative error ``e_c`` grows,
        ``w_R · (1 − (1 − r) clip((e_c − e_0) / e_r, 0, 1))`` (``[retarget.reroot]`` ``arm_start``, ``arm_ramp``,
        ``orientation_scale`` r): with the shoulders re-rooted the positions are reachable, and the paper's
        orientation tasks are for links whose positions are not (§6.1). At the stage-2 weights (w_p = 10², w_R = 5²)
        the shoulder link's orientation — three rows on arm joints 1–2 — held 01_03's left arm 0.3 m off."""
        cfg, positions, columns = self.cfg.retarget.reroot, clip.targets.positions[t], self._columns
        stage2, shifts = self._stage_weights["stage2"], {}
        for root in roots:
            chain = self.arm_chains[root]
            shift = weights[root] * (self.robot.frame_position(root) - positions[columns[root]])
            scale = 1.0 - (1.0 - cfg.orientation_scale) * _ramp(misses[root], cfg.arm_start, cfg.arm_ramp)
            for link in chain:
                shifts[link] = shift
                self.tasks[link].set_target_arrays(clip.targets.rotations[t, columns[link]], positions[columns[link]]
                                                   + shift)
                w_p, w_r = stage2[columns[link]]
                self.tasks[link].set_weights(w_p, w_r * scale)
        result = clip.arm_solver.solve(q, clip.arm_stacks[roots], free=self.arm_passes[roots][1])
        return result.q, result, shifts

    def _solve_errors(self, body, arm_pass: tuple | None) -> np.ndarray:
        """(L, 2) task errors against the targets as built, in target order, from the solves themselves (no FK):
        the last table solve's, and where an arm pass followed it (``(its result, link -> target shift)``), its own
        for its links: their position residuals ``p − (p* + d)`` plus the shift ``d``, their rotation residuals as
        they are (the pass moves only its arms' joints, so the other links keep the table solve's errors)."""
        residual = body.errors.residual[body.errors.frame_rows].reshape(-1, 2, 3)[self._order(body.task_names)]
        if arm_pass is not None:
            arm, shifts = arm_pass
            moved = arm.errors.residual[arm.errors.frame_rows].reshape(-1, 2, 3)
            moved[:, 0] += np.array([shifts[link] for link in arm.task_names])
            residual[self._arm_targets(arm.task_names)] = moved
        return np.sqrt(np.square(residual).sum(axis=2))

    def _arm_targets(self, task_names: tuple[str, ...]) -> list[int]:
        """The target column of each task of an arm pass, in its task order (cached per order)."""
        columns = self._arm_pass_columns.get(task_names)
        if columns is None:
            columns = self._arm_pass_columns[task_names] = [self._columns[link] for link in task_names]
        return columns

    def _order(self, task_names: tuple[str, ...]) -> list[int]:
        """Index of each target link in a solve's task order (cached per order)."""
        order = self._link_order.get(task_names)
        if order is None:
            order = self._link_order[task_names] = [task_names.index(link) for link in self._columns]
        return order

    def _fk_errors(self, q: np.ndarray, targets: TargetSequence, t: int) -> np.ndarray:
        """(L, 2) position / rotation error of every task link at ``q`` against frame ``t`` of ``targets``
        (the frame tasks' residual norms, on task objects of its own)."""
        for k, task in enumerate(self._error_batch.tasks):
            task.set_target_arrays(targets.rotations[t, k], targets.positions[t, k])
        self._error_batch.read_targets()
        self.robot.update(q)
        self._error_batch.evaluate(self.robot, self._error_rows[0], self._error_rows[1])
        return np.sqrt(np.square(self._error_rows[0].reshape(-1, 2, 3)).sum(axis=2))

    def _torso_yaw_band(self, chest_yaw: float) -> tuple[float, float]:
        """Allowed torso_joint4: ``chest_yaw ± max_torso_yaw`` within the joint's range (its nearer end
        when they do not meet)."""
        half, (lowest, highest) = self.cfg.retarget.yaw.max_torso_yaw, self._torso_yaw_range
        low, high = max(chest_yaw - half, lowest), min(chest_yaw + half, highest)
        return (low, high) if low <= high else ((highest,) * 2 if low > highest else (lowest,) * 2)

    def _yaw_safeguard(self, q: np.ndarray, chest_yaw: float, rate_limit: VelocityLimit) -> float:
        """Move the part of torso_joint4 beyond ``chest_yaw ± max_torso_yaw`` into the base yaw (in place), as far
        as the frame's velocity bound lets torso_joint4 move (the rest is left to the next frame's IK)."""
        low, high = self._torso_yaw_band(chest_yaw)
        yaw = float(q[TORSO_YAW])
        slowest, fastest = rate_limit.interval(TORSO_YAW)
        excess = yaw - min(max(min(max(yaw, low), high), slowest), fastest)
        q[TORSO_YAW] -= excess
        q[BASE_YAW] += excess
        return float(excess)

    def _arm_qp(self) -> QPConfig:
        """The arm pass's solver settings: at most ``[retarget.reroot] iterations`` steps, judged on its own weighted
        objective ``sqrt(Σ w‖e‖²)`` with ``tolerance``. GMR's ``task_norms`` measure counts an orientation residual
        (rad) like a position one (m) whatever the weights, so it refused the steps the yielding orientation
        weights ask for (01_03: the left arm stayed 0.3 m off)."""
        reroot = self.cfg.retarget.reroot
        return self.qp.replace(max_iterations=reroot.iterations, progress_metric="weighted",
                               convergence_tolerance=reroot.tolerance)

    def _prepare(self, motion: HumanMotion) -> _Clip:
        """Targets, squat gate and chest yaw of the clip (paper §6.2, §7, §6.3), the frame's limits and solver."""
        cfg, robot = self.cfg, self.robot
        targets = build_targets(motion, cfg.retarget)
        rate_limit = VelocityLimit(robot, cfg.retarget.frame_velocity_scale / motion.fps)
        yaw_band = CoordinateBand(robot.nv, TORSO_YAW, self.qp.limit_gain)
        limits = [ConfigurationLimit(robot, self.qp.limit_gain), yaw_band]
        limits += [rate_limit] if cfg.retarget.frame_velocity_limit else []
        T, L = motion.num_frames, len(targets.link_names)
        if self.seeder is not None:
            self.seeder.reset()
        solver, arm_solver = IKSolver(robot, self.qp, limits=limits), IKSolver(robot, self._arm_qp(), limits=limits)
        return _Clip(
            targets=targets,
            gate=SquatGate.from_motion(motion, cfg.retarget.squat), chest_yaw=chest_relative_yaw(motion),
            guarded=(pelvis_tilt(motion) <= cfg.retarget.squat.max_pelvis_tilt) & cfg.retarget.yaw.enabled,
            rate_limit=rate_limit, yaw_band=yaw_band, solver=solver, arm_solver=arm_solver,
            table_stack=solver.stack(self.levels),
            arm_stacks={roots: arm_solver.stack(levels) for roots, (levels, _) in self.arm_passes.items()},
            qs=np.empty((T, robot.nq)), task_errors=np.empty((T, L, 2)), iterations=np.zeros(T, int),
            fallbacks=np.zeros(T, int), yaw_moved=np.zeros(T), seeded=np.zeros(T, int))

    def _warm_start(self, clip: _Clip, t: int, q: np.ndarray) -> np.ndarray:
        """The frame's first iterate: the base at the root target's planar position (the frame's largest move, and
        linear), yaw and body joints extrapolated at the previous frame's velocity, ``2 q_{t−1} − q_{t−2}``, within the
        position limits (inside the frame velocity bound too: the step is the previous one). Extrapolating: 12_01
        4.5 → 3.4, 02_01 7.2 → 5.8 IK iterations per frame at equal error."""
        q = q.copy()
        if t >= 2:
            joints = q[2:]
            np.subtract(np.multiply(joints, 2.0, out=joints), clip.qs[t - 2, 2:], out=joints)
            np.minimum(np.maximum(joints, self.lower[2:], out=joints), self.upper[2:], out=joints)  # np.clip
        q[:2] = clip.targets.positions[t, 0, :2]
        return q

    def _frame(self, clip: _Clip, t: int, q: np.ndarray) -> np.ndarray:
        """Algorithm 1 on frame ``t`` from the previous frame's ``q``; fills row ``t`` of the clip's outputs."""
        cfg = self.cfg.retarget
        with self.timer("targets_and_gate"):
            self._set_targets(clip.targets, t)
            self.posture.set_reference(self._posture_pull * q)  # toward the previous frame (the base has no pull)
            q = self._warm_start(clip, t, q)
            if cfg.yaw.enabled and cfg.yaw.in_ik and clip.guarded[t]:
                clip.yaw_band.set(*self._torso_yaw_band(float(clip.chest_yaw[t])))
            else:
                clip.yaw_band.clear()
        muted = self.seeder.moving_links() if self.seeder is not None else frozenset()
        q, results = self._solve_tables(clip, q, t == 0, muted)
        with self.timer("squat_arm_reik"):
            blended = clip.gate.override[t] > 0.0
            if blended:
                q = self._substitute_torso(clip, q, t)
                self.robot.update(q)
            body, arm_pass = results[-1], None
            reroot, misses = self._arm_state(clip, t, None if blended else body)
            roots = frozenset(root for root in self.arm_chains
                              if reroot[root] > 0.0 or misses[root] > cfg.reroot.arm_start)
            if roots:
                q, arm_result, shifts = self._reroot_arms(clip, q, t, reroot, misses, roots)
                results.append(arm_result)
                arm_pass = (arm_result, shifts)
        q = q.copy()
        if self.seeder is not None:
            with self.timer("arm_seeding"):
                before = q.copy()
                clip.seeded[t] = self.seeder.apply(q, clip.targets.positions[t], clip.targets.rotations[t],
                                                   clip.rate_limit)
                seeded = not same_configuration(before, q)
        else:
            seeded = False
        with self.timer("yaw_and_bookkeeping"):
            clip.yaw_moved[t] = (self._yaw_safeguard(q, float(clip.chest_yaw[t]), clip.rate_limit)
                                 if clip.guarded[t] else 0.0)
            moved = clip.gate.override[t] > 0.0 or clip.yaw_moved[t] != 0.0 or seeded  # q is no solve's own
            clip.task_errors[t] = self._fk_errors(q, clip.targets, t) if moved else self._solve_errors(body, arm_pass)
            clip.iterations[t] = sum(r.iterations for r in results)
            clip.fallbacks[t] = sum(r.fallbacks for r in results)
            if clip.fallbacks[t]:
                statuses = ", ".join(sorted({status for r in results for status in r.statuses}))
                LOG.warning("frame %d: %d QP(s) failed (%s); used the damped least-squares fallback step",
                            t, clip.fallbacks[t], statuses)
            clip.qs[t] = q
            clip.rate_limit.anchor = q if cfg.frame_velocity_limit else None
        return q

    def run(self, motion: HumanMotion, progress: bool = False) -> RetargetResult:
        """Algorithm 1 over every frame of ``motion`` (already canonical, resampled and centred)."""
        self.timer = StageTimer()
        with self.timer("targets_and_gate"):
            clip = self._prepare(motion)
        q = self.initial_configuration(clip.targets)
        for t in tqdm(range(clip.num_frames), disable=not progress, desc="retarget", unit="frame"):
            q = self._frame(clip, t, q)
        qs, task_errors = clip.qs, clip.task_errors
        with self.timer("output_ema"):
            if self.cfg.retarget.output_ema < 1.0:  # the saved sequence is the smoothed one: so are its errors
                qs = _output_ema(qs, self.cfg.retarget.output_ema)
                task_errors = np.array([self._fk_errors(q, clip.targets, t) for t, q in enumerate(qs)])
        return RetargetResult(motion.fps, qs[:, :3].copy(), qs[:, 3:].copy(), clip.targets, clip.gate, task_errors,
                              clip.iterations, clip.fallbacks, clip.yaw_moved, clip.seeded, dict(self.timer.seconds))


def _posture_task(robot: RobotModel, cfg: Config) -> tuple[PostureTask, np.ndarray]:
    """Posture regularisation (``[retarget.posture]``): every body joint toward the previous frame with
    ``smoothness_weight`` w_s, torso joints 1–3 toward upright (0) with ``torso_weight`` w_t too; base free.

    Per coordinate ``w_s (q − q_prev)² + w_t q² = (w_s + w_t)(q − c q_prev)² + const`` with the pull
    ``c = w_s / (w_s + w_t)``, so one :class:`PostureTask` of weight ``w_s + w_t`` and reference
    ``c ⊙ q_prev`` carries both. Returns the task and ``c`` (nv,).
    """
    posture = cfg.retarget.posture
    weights = np.zeros(robot.nv)
    weights[3:] = posture.smoothness_weight
    weights[TORSO_BLEND] += posture.torso_weight
    pull = np.divide(np.where(weights > 0, posture.smoothness_weight, 0.0), weights, out=np.zeros(robot.nv),
                     where=weights > 0)
    return PostureTask(weights, robot.neutral()), pull


def stage_weights(cfg: Config, stage: str) -> list[tuple[float, float]]:
    """QP weights ``(w_p, w_R)`` of every task of one table, in task order; with ``weight_semantics = "cost"``
    the table's numbers are mink costs and the QP weight is cost²."""
    power = 2 if cfg.retarget.weight_semantics == "cost" else 1
    return [(w_p**power, w_r**power) for w_p, w_r in (getattr(t, stage) for t in cfg.retarget.tasks)]


def arm_chains(cfg: Config) -> dict[str, list[str]]:
    """Arm chain root link (an arm task without parent) -> the links of its chain, root first."""
    by_human = {t.human: t for t in cfg.retarget.tasks}
    chains: dict[str, list[str]] = {}
    for task in cfg.retarget.tasks:
        if not task.arm:
            continue
        root = task
        while root.parent is not None:
            root = by_human[root.parent]
        chains.setdefault(root.link, [])
        chains[root.link].append(task.link)
    return chains


def _arm_passes(robot: RobotModel, tasks: dict[str, FrameTask], arm_chains: dict[str, list[str]]
                ) -> dict[frozenset[str], tuple[list[list[FrameTask]], np.ndarray]]:
    """For every non-empty set of arm chain roots, the arm pass's one task level (those chains' tasks) and its free
    coordinates (those arms' joints): an arm pass solves only the arms that need it."""
    passes = {}
    for count in range(1, len(arm_chains) + 1):
        for roots in itertools.combinations(arm_chains, count):
            level = [tasks[link] for root in roots for link in arm_chains[root]]
            free = coordinate_mask(robot, [name for root in roots for name in _arm_joints(root)])
            passes[frozenset(roots)] = ([level], free)
    return passes


def _seeded_arms(arm_chains: dict[str, list[str]], links: list[str]) -> list[ArmChain]:
    """The two arms of :mod:`r1opt.retarget.seeding`: each arm chain's shoulder, elbow and wrist task links
    (root first, as :func:`arm_chains` orders them) and their columns in the targets."""
    chains = []
    for root, chain in arm_chains.items():
        shoulder, elbow, wrist = chain
        chains.append(ArmChain(_arm_joints(root), (shoulder, elbow, wrist), tuple(links.index(link) for link in chain)))
    return chains


def _arm_joints(root: str) -> list[str]:
    """The joints of the arm whose chain starts at the link ``root`` (``left_…`` or ``right_…``)."""
    sides = {"left": LEFT_ARM_JOINTS, "right": RIGHT_ARM_JOINTS}
    return next(joints for side, joints in sides.items() if root.startswith(side))


def _distance(a: list[float], b: list[float]) -> float:
    """``‖a − b‖`` of two 3-vectors as plain floats (a few a frame: NumPy's dispatch costs more than the sums)."""
    x, y, z = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(x * x + y * y + z * z)


def _ramp(value: float, start: float, width: float) -> float:
    """``clip((value − start) / width, 0, 1)``."""
    return min(max((value - start) / width, 0.0), 1.0)


def _output_ema(qs: np.ndarray, weight: float) -> np.ndarray:
    """Optional EMA of the saved sequence: ``q̄_t = a q_t + (1 − a) q̄_{t−1}`` (``a = 1``: unchanged).

    A convex combination of in-limit configurations stays in the (box) limits, and it never moves a
    frame more than the raw sequence did, so the velocity bound holds too.
    """
    return qs if weight >= 1.0 else low_pass(qs, weight)
