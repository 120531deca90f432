"""The per-sequence retargeting algorithm (paper Algorithm 1) on the hierarchical QP layer.

Per frame t, warm-started from frame t−1 with the base moved to the root target's planar position (the
frame's largest move, and linear: 02_01 walk 5.9 → 5.3 IK iterations per frame at equal error):

1. targets of every task link (:mod:`r1opt.retarget.targets`, paper §6.2);
2. stage-1 then stage-2 task tables (Appendix A), each solved to convergence (bounded iterations);
3. where the squat gate is active (ρ_t > 0, §7): blend torso joints 1–3 toward ``q^squat_max``, update
   FK, re-root each arm chain at the folded shoulder and re-solve the arm tasks with only the arm
   joints free. Re-rooting (our reading of "prevents the arms from remaining attached to the
   pre-folding shoulder position"): with ``d = ρ_t (p_shoulder(q) − p*_shoulder)``, every target of the
   chain (shoulder, elbow, wrist) moves by ``d``, so the elbow and wrist keep their shoulder-relative
   targets while the shoulder target follows the synthesized torso; the saved ``targets`` are these;
4. the yaw safeguard (§6.3): torso_joint4 may differ from the human chest-relative yaw by at most
   ``max_torso_yaw``; any excess moves into the base yaw. With ``yaw.in_ik`` (default) that band is also
   torso_joint4's position bound in the frame's QPs, so the IK turns the base itself and the arms follow;
   the correction after the IK then only removes what the limit gain left. Headings are only defined
   for an upright body, so frames whose pelvis tilts more than ``max_pelvis_tilt`` from vertical are left alone.

Every step is bounded by the joint position limits and, with ``retarget.frame_velocity_limit``, by the
joint velocity limits over one frame (``|q_t − q_{t−1}| ≤ v_max / fps``, :class:`FrameVelocityLimit`);
without it the planner's TOPP-RA stage re-times a reference that moves too fast.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.signal import lfilter
from tqdm import tqdm

from r1opt.config import Config
from r1opt.qp.config import QPConfig
from r1opt.human.motion import HumanMotion
from r1opt.kinematics import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, RobotModel
from r1opt.qp import TASK_ROWS, ConfigurationLimit, FrameTask, FrameTaskBatch, IKSolver, PostureTask, coordinate_mask
from r1opt.retarget.squat import SquatGate, blend_torso, pelvis_tilt
from r1opt.human.skeleton import wxyz_to_matrices
from r1opt.retarget.targets import TargetSequence, build_targets, heading_yaw

LOG = logging.getLogger(__name__)
TORSO_BLEND = slice(3, 6)  # torso_joint1..3 in the IK configuration
TORSO_YAW = 6  # torso_joint4
BASE_YAW = 2


class FrameVelocityLimit:
    """``|q ⊕ Δq − q_anchor| ≤ v_max·Δt``: joint speed bound over one frame of the clip.

    The anchor is the previous frame's solution, so the bound holds for the frame's total motion
    however many IK iterations it takes: ``q_anchor − q − v_max Δt ≤ Δq ≤ q_anchor − q + v_max Δt``.
    """

    def __init__(self, robot: RobotModel, frame_dt: float):
        self.max_step = robot.velocity_limits() * frame_dt
        self.anchor: np.ndarray | None = None

    def bounds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.anchor is None:
            return np.full_like(q, -np.inf), np.full_like(q, np.inf)
        return self.anchor - q - self.max_step, self.anchor - q + self.max_step

    def clip(self, q: np.ndarray) -> np.ndarray:
        """``q`` clipped into the frame's box (for values set directly, like the torso blend)."""
        if self.anchor is None:
            return q
        return np.clip(q, self.anchor - self.max_step, self.anchor + self.max_step)


@dataclass
class StageTimer:
    """Accumulated wall time per named stage (seconds)."""

    seconds: dict[str, float] = field(default_factory=dict)

    def add(self, stage: str, start: float) -> float:
        now = time.perf_counter()
        self.seconds[stage] = self.seconds.get(stage, 0.0) + now - start
        return now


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
    timings: dict[str, float]  # seconds per stage

    @property
    def num_frames(self) -> int:
        return self.base_pose.shape[0]


def _levels(tasks: dict[str, FrameTask], cfg: Config) -> list[list[FrameTask]]:
    """Task lists by priority level (level 1 first); weighted mode merges them into one QP."""
    priorities = sorted({t.priority for t in cfg.retarget.tasks})
    return [[tasks[t.link] for t in cfg.retarget.tasks if t.priority == p] for p in priorities]


def chest_relative_yaw(motion: HumanMotion) -> np.ndarray:
    """(T,) yaw of spine3 relative to the pelvis heading, wrapped to (−π, π]."""
    def yaw(joint: str) -> np.ndarray:
        return heading_yaw(wxyz_to_matrices(motion.rotations[:, motion.index(joint)]))
    return np.angle(np.exp(1j * (yaw("spine3") - yaw("pelvis"))))


class Retargeter:
    """Retarget clips onto the R1 Pro with one config; QP workspaces persist across frames."""

    def __init__(self, cfg: Config, qp: QPConfig | None = None):
        self.cfg = cfg
        self.qp = qp or cfg.qp
        self.robot = RobotModel.ik(cfg.robot.urdf)
        self.tasks = {t.link: FrameTask(t.link, *t.stage1) for t in cfg.retarget.tasks}
        self._stage_weights = {stage: _stage_weights(cfg, stage) for stage in ("stage1", "stage2")}
        self.posture, self._posture_pull = _posture_task(self.robot, cfg)
        self.levels = _levels(self.tasks, cfg)
        self.levels[-1].append(self.posture)
        self.arm_level = [[self.tasks[t.link] for t in cfg.retarget.tasks if t.arm]]
        self.arm_mask = coordinate_mask(self.robot, LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS)
        self.arm_chains = _arm_chains(cfg)
        self.lower, self.upper = self.robot.position_limits()
        # one throwaway solve loads the compiled QP kernels (once per process, ~0.5 s from numba's disk
        # cache) here rather than inside the first clip's timings
        IKSolver(self.robot, self.qp).solve(self.robot.neutral(), self.levels)
        self._torso_yaw_range = (float(self.lower[TORSO_YAW]), float(self.upper[TORSO_YAW]))
        links = [t.link for t in cfg.retarget.tasks]  # the order of the targets' links
        self._link_order: dict[tuple[str, ...], list[int]] = {}  # a solve's task order -> index of each target link
        self._error_batch = FrameTaskBatch([FrameTask(link, 1.0, 1.0) for link in links], self.robot.nv)
        self._error_rows = (np.zeros(TASK_ROWS * len(links)), np.zeros((TASK_ROWS * len(links), self.robot.nv)))

    def initial_configuration(self, targets: TargetSequence) -> np.ndarray:
        """Neutral body, base at the first root target's planar position and heading."""
        q = self.robot.neutral()
        root = targets.link_names.index(self.cfg.retarget.tasks[0].link)
        q[:2] = targets.positions[0, root, :2]
        q[BASE_YAW] = heading_yaw(targets.rotations[0, root])
        return q

    def _set_targets(self, targets: TargetSequence, t: int) -> None:
        for k, link in enumerate(targets.link_names):
            self.tasks[link].set_target_arrays(targets.rotations[t, k], targets.positions[t, k])

    def _set_stage(self, stage: str) -> None:
        """Weights of one task table (:func:`_stage_weights`)."""
        for task, (w_p, w_r) in zip(self.tasks.values(), self._stage_weights[stage]):
            task.set_weights(w_p, w_r)

    def _solve_tables(self, solver: IKSolver, q: np.ndarray, rounds: int, timer: StageTimer) -> tuple[np.ndarray, list]:
        """Stage-1 then stage-2 task tables, each up to ``rounds`` solve calls until converged."""
        results = []
        for stage in ("stage1", "stage2"):
            start = time.perf_counter()
            self._set_stage(stage)
            for _ in range(rounds):
                results.append(solver.solve(q, self.levels))
                q = results[-1].q
                if results[-1].converged:
                    break
            timer.add(f"ik_{stage}", start)
        return q, results

    def _substitute_torso(self, solver: IKSolver, q: np.ndarray, rho: float, posture: np.ndarray,
                          rate_limit: FrameVelocityLimit, solved: TargetSequence, t: int):
        """Blend torso joints 1–3 toward the squat posture, re-root the arm chains (``solved`` frame ``t``
        in place) and re-solve the arm tasks with only the arm joints free (paper §7.3)."""
        q = q.copy()
        q[TORSO_BLEND] = blend_torso(q[TORSO_BLEND], rho, posture)
        q = np.clip(rate_limit.clip(q), self.lower, self.upper)
        self.robot.update(q)
        link_index = {link: k for k, link in enumerate(solved.link_names)}
        self._reroot_arm_targets(solved.positions[t], link_index, rho)
        self._set_targets(solved, t)
        result = solver.solve(q, self.arm_level, free=self.arm_mask)
        return result.q, result

    def _frame_errors(self, last, q: np.ndarray, solved: TargetSequence, t: int, recompute: bool) -> np.ndarray:
        """(L, 2) task errors at the saved ``q``: the last solve's own, or by FK when ``q`` changed after it."""
        if not recompute:
            order = self._link_order.get(last.task_names)
            if order is None:
                order = self._link_order[last.task_names] = [last.task_names.index(link) for link in solved.link_names]
            return last.task_errors[order]
        return self._fk_errors(q, solved, t)

    def _fk_errors(self, q: np.ndarray, targets: TargetSequence, t: int) -> np.ndarray:
        """(L, 2) position / rotation error of every task link at ``q`` against frame ``t`` of ``targets``
        (the frame tasks' residual norms, on task objects of its own)."""
        for k, task in enumerate(self._error_batch.tasks):
            task.set_target_arrays(targets.rotations[t, k], targets.positions[t, k])
        self._error_batch.read_targets()
        self.robot.update(q)
        self._error_batch.evaluate(self.robot, self._error_rows[0], self._error_rows[1])
        return np.sqrt(np.square(self._error_rows[0].reshape(-1, 2, 3)).sum(axis=2))

    def _reroot_arm_targets(self, positions: np.ndarray, link_index: dict[str, int], rho: float) -> None:
        """Move each arm chain's targets (in place, one frame) by ρ (p_shoulder(q) − p*_shoulder)."""
        for root, chain in self.arm_chains.items():
            shift = rho * (self.robot.frame_placement(root).translation - positions[link_index[root]])
            for link in chain:
                positions[link_index[link]] += shift

    def _torso_yaw_band(self, chest_yaw: float) -> tuple[float, float]:
        """Allowed torso_joint4: ``chest_yaw ± max_torso_yaw`` within the joint's range (its nearer end
        when they do not meet)."""
        half, (lowest, highest) = self.cfg.retarget.yaw.max_torso_yaw, self._torso_yaw_range
        low, high = max(chest_yaw - half, lowest), min(chest_yaw + half, highest)
        return (low, high) if low <= high else ((highest,) * 2 if low > highest else (lowest,) * 2)

    def _bound_torso_yaw(self, limit: ConfigurationLimit, chest_yaw: float | None) -> None:
        """The safeguard inside the IK (``yaw.in_ik``): torso_joint4's position bounds for this frame are the
        band of :meth:`_torso_yaw_band` (the joint's own on frames without a heading, ``chest_yaw`` None),
        so the IK itself turns the base for the rest of the heading and the arms follow."""
        low, high = self._torso_yaw_range if chest_yaw is None else self._torso_yaw_band(chest_yaw)
        limit.lower[TORSO_YAW], limit.upper[TORSO_YAW] = low, high

    def _yaw_safeguard(self, q: np.ndarray, chest_yaw: float) -> float:
        """Move the part of torso_joint4 beyond ``chest_yaw ± max_torso_yaw`` into the base yaw (in place)."""
        low, high = self._torso_yaw_band(chest_yaw)
        yaw = float(q[TORSO_YAW])
        excess = yaw - min(max(yaw, low), high)
        q[TORSO_YAW] -= excess
        q[BASE_YAW] += excess
        return float(excess)

    def run(self, motion: HumanMotion, progress: bool = False) -> RetargetResult:
        """Algorithm 1 over every frame of ``motion`` (already canonical, resampled and centred)."""
        cfg, robot = self.cfg, self.robot
        timer = StageTimer()
        start = time.perf_counter()
        targets = build_targets(motion, cfg.retarget)
        gate = SquatGate.from_motion(motion, cfg.retarget.squat)
        chest_yaw = chest_relative_yaw(motion)
        upright = pelvis_tilt(motion) <= cfg.retarget.squat.max_pelvis_tilt
        start = timer.add("targets_and_gate", start)
        rate_limit = FrameVelocityLimit(robot, 1.0 / motion.fps)
        position_limit = ConfigurationLimit(robot, self.qp.limit_gain)
        limits = [position_limit] + ([rate_limit] if cfg.retarget.frame_velocity_limit else [])
        yaw_cfg = cfg.retarget.yaw
        guarded = upright & yaw_cfg.enabled  # frames the safeguard acts on
        solver = IKSolver(robot, self.qp, limits=limits)
        posture = np.asarray(cfg.retarget.squat.torso_posture)
        T, L = motion.num_frames, len(targets.link_names)
        qs = np.empty((T, robot.nq))
        task_errors = np.empty((T, L, 2))
        iterations, fallbacks, yaw_moved = np.zeros(T, int), np.zeros(T, int), np.zeros(T)
        q = self.initial_configuration(targets)
        solved = TargetSequence(targets.link_names, targets.positions.copy(), targets.rotations)  # re-rooted in squats
        root = targets.link_names.index(cfg.retarget.tasks[0].link)
        for t in tqdm(range(T), disable=not progress, desc="retarget", unit="frame"):
            self._set_targets(targets, t)
            q = q.copy()
            q[:2] = targets.positions[t, root, :2]  # warm start: the base at the root target
            self.posture.set_reference(self._posture_pull * q)
            if yaw_cfg.enabled and yaw_cfg.in_ik:
                self._bound_torso_yaw(position_limit, float(chest_yaw[t]) if guarded[t] else None)
            start = timer.add("targets_and_gate", start)
            q, results = self._solve_tables(solver, q, cfg.retarget.first_frame_rounds if t == 0 else 1, timer)
            start = time.perf_counter()
            if gate.override[t] > 0.0:
                q, arm_result = self._substitute_torso(solver, q, gate.override[t], posture, rate_limit, solved, t)
                results.append(arm_result)
                start = timer.add("squat_arm_reik", start)
            q = q.copy()
            yaw_moved[t] = self._yaw_safeguard(q, float(chest_yaw[t])) if guarded[t] else 0.0
            changed = gate.override[t] > 0.0 or yaw_moved[t] != 0.0  # q is no longer stage 2's own
            task_errors[t] = self._frame_errors(results[-1], q, solved, t, recompute=changed)
            iterations[t] = sum(r.iterations for r in results)
            fallbacks[t] = sum(r.fallbacks for r in results)
            if fallbacks[t]:
                statuses = sorted({status for r in results for status in r.statuses})
                LOG.warning("frame %d: %d QP(s) failed (%s); used the damped least-squares fallback step", t, fallbacks[t], ", ".join(statuses))
            qs[t] = q
            rate_limit.anchor = q if cfg.retarget.frame_velocity_limit else None
            start = timer.add("yaw_and_bookkeeping", start)
        if cfg.retarget.output_ema < 1.0:  # the saved sequence is the smoothed one: so are its errors
            qs = _output_ema(qs, cfg.retarget.output_ema)
            task_errors = np.array([self._fk_errors(q, solved, t) for t, q in enumerate(qs)])
        timer.add("output_ema", start)
        return RetargetResult(motion.fps, qs[:, :3].copy(), qs[:, 3:].copy(), solved, gate, task_errors,
                              iterations, fallbacks, yaw_moved, timer.seconds)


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
    pull = np.divide(np.where(weights > 0, posture.smoothness_weight, 0.0), weights, out=np.zeros(robot.nv), where=weights > 0)
    return PostureTask(weights, robot.neutral()), pull


def _stage_weights(cfg: Config, stage: str) -> list[tuple[float, float]]:
    """QP weights ``(w_p, w_R)`` of every task of one table, in task order; with ``weight_semantics = "cost"``
    the table's numbers are mink costs and the QP weight is cost²."""
    power = 2 if cfg.retarget.weight_semantics == "cost" else 1
    return [(w_p**power, w_r**power) for w_p, w_r in (getattr(t, stage) for t in cfg.retarget.tasks)]


def _arm_chains(cfg: Config) -> dict[str, list[str]]:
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


def _output_ema(qs: np.ndarray, weight: float) -> np.ndarray:
    """Optional EMA of the saved sequence: ``q̄_t = a q_t + (1 − a) q̄_{t−1}`` (``a = 1``: unchanged).

    A convex combination of in-limit configurations stays in the (box) limits, and it never moves a
    frame more than the raw sequence did, so the velocity bound holds too.
    """
    if weight >= 1.0:
        return qs
    zi = (1.0 - weight) * qs[:1]
    out, _ = lfilter([weight], [1.0, weight - 1.0], qs, axis=0, zi=zi)
    return out
