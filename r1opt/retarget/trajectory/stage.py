"""The trajectory stage: the per-frame IK's sequence re-solved as one QP over the clip, within the limits.

1. Linearise the stage-2 task table at the per-frame solution and solve the QP without its hard limits
   (one banded Cholesky over the clip): the smoothed motion, from which the timing is chosen
   (:mod:`~r1opt.retarget.trajectory.timescale`);
2. at that timing (the per-frame solution and the targets resampled when slowed down), in overlapping
   windows, each warm-started from the previous one and starting at its last frames (held fixed): a few
   Gauss–Newton iterations, each the window's QP (:mod:`~r1opt.retarget.trajectory.problem`) linearised at
   the previous iterate and solved by the configured solver (:mod:`~r1opt.retarget.trajectory.backends`);
3. task errors of the result by FK, and the largest use of each limit (``report.limit_use``: 1 = at the limit).

Balance is part of the QP: the COM and the ZMP stay inside the wheel triangle the screening layers test
(:mod:`~r1opt.retarget.trajectory.balance`), re-linearised while the exact ones are outside, and so are the joint
torques (:mod:`~r1opt.retarget.trajectory.effort`). Both are *elastic* rows — an exact L1 penalty
``ρ · max(0, l − aᵀx, aᵀx − u)`` instead of a hard bound (``balance_penalty`` per cm, ``effort_penalty`` per effort
limit; :class:`~r1opt.retarget.trajectory.admm.SparseQP`) — so every window QP has a solution. Where the body can
balance and hold the torques they are met exactly (``ρ`` above the rows' multipliers: 10³ keeps the demo, squat,
walks and overhead as they were with hard rows, task errors within 0.3 %; 300 left 43 frames of 01_03 over their
torque and moved the demo's task error by 2 %); where it cannot (a bend whose hands reach the floor; the per-frame
IK's point, whose ZMP can be metres outside) their violation is minimised, and the frames left outside are reported
(``unbalanced_frames``, ``over_effort_frames``). With hard rows, 9 of 25 windows of demo, bend, 01_03, 05_06 and
squat had an infeasible first QP, which ran to the solver's stall rule and was solved again without the body trust
region, then without the balance and torque rows (and a window, or the whole clip, without its torque rows: 01_03
fell in the rollout where one was).

A still person gets a still base: where the smoothed base's wheel contacts move slower than the decoder's
``s_off`` for ``hold_min_s`` or longer (:func:`still_base`), the base is held (``Δ(x, y, ψ) = 0``) and the body
takes up the pelvis's residual sway — its wheels would neither steer nor roll for it anyway.

The base's acceleration weight follows the planner's planar cutoff ``f_c``: for the quadratic
``k e² + w_a ë²`` the base follows a pelvis oscillation of angular frequency ``ω`` with gain
``1 / (1 + (w_a / k) ω⁴)``, so ``w_a = k / (2π f_c)⁴`` — ``k`` the tasks' stiffness on that coordinate —
passes what lies below ``f_c`` and damps the sway and jitter above it, which neither the base planner nor
the wheels should see.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_opening

from r1opt.config import Config
from r1opt.kinematics import RobotModel
from r1opt.kinematics.planar import zero_phase_low_pass
from r1opt.qp import TASK_ROWS, FrameTask, FrameTaskBatch
from r1opt.retarget.retargeter import RetargetResult, stage_weights
from r1opt.retarget.squat import SquatGate
from r1opt.retarget.targets import TargetSequence
from r1opt.retarget.trajectory.admm import ADMMSettings, BandedCholesky, SparseQP
from r1opt.retarget.trajectory.arms import ArmRows, ArmState
from r1opt.retarget.trajectory.backends import TrajectorySolver
from r1opt.retarget.trajectory.balance import BalanceLinearization, SupportRegion, balance_within, com_base, zmp_base
from r1opt.retarget.trajectory.config import TrajectoryConfig
from r1opt.retarget.trajectory.effort import EffortLimits, effort_rows, effort_within, torques
from r1opt.retarget.trajectory.problem import NV, RobotLimits, Smoothing, WindowData, cost, limit_rows, window_qp
from r1opt.retarget.trajectory.timescale import (
    interpolate,
    interpolate_rotations,
    limit_ratios,
    local_slowdown,
    nearest,
    path_times,
    required_slowdown,
)

TORSO_BLEND = slice(3, 6)  # torso joints 1–3 in the IK configuration
FIXED_FRAMES = 3  # frames of the previous window a window starts from (speed, acceleration and jerk continuity)
#: linearisations after ``outer_iterations`` while the exact base twist or twist rate still breaks its bound, or
#: the COM / ZMP leaves the support triangle; the yaw trust region halves each time, so the twist rows become
#: exact as the iterations go (draw seed 3944300 of the limits test, 51 frames at 6x speed, 40-frame windows: a
#: fixed region left 1.089 of the twist rate at a window junction; halving leaves 0.98-0.999)
TWIST_ITERATIONS = 8


@dataclass(frozen=True)
class TrajectoryReport:
    """What the stage did to a clip (``meta["trajectory"]`` of the raw file)."""

    seconds: float
    slowdown: float  # output duration / input duration
    max_local_slowdown: float  # the largest k_t (the piecewise slowdown's peak)
    required_slowdown: float  # max k*_t of the smoothed motion at the human's timing
    binding: str  # the limit that set k* ("velocity", "acceleration", "twist", "twist_rate") and where
    feasible: bool  # k* / (1 + excess) within max_slowdown
    held_frames: int  # frames whose base the stage held still
    windows: int
    qp_solves: int
    solver_iterations: int
    solver_fallbacks: int  # QPs ours left to the fallback backend
    solver_failures: int  # QPs no solver settled (the window keeps its previous iterate)
    limit_use: dict[str, float]  # max |value| / limit over the output per limit kind (≤ 1: within)
    source_frames: np.ndarray  # (T_out,) the input frame (fractional) each output frame shows: the time map
    # output frames whose exact COM or ZMP is outside the support triangle / a joint torque beyond its effort limit
    # (the elastic rows left violated: the best the body could do there; empty without balance / effort rows)
    unbalanced_frames: np.ndarray
    over_effort_frames: np.ndarray

    def to_meta(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Linearization:
    """Task residuals (N, 6L) and Jacobians (N, 6L, 21) at configurations ``q`` (N, 21)."""

    q: np.ndarray
    error: np.ndarray
    jacobian: np.ndarray

    def subset(self, frames: slice) -> "Linearization":
        return Linearization(self.q[frames], self.error[frames], self.jacobian[frames])


@dataclass(frozen=True)
class TrajectoryResult:
    """The re-solved sequence (a :class:`RetargetResult` at the output timing) and its report."""

    result: RetargetResult
    report: TrajectoryReport


def wheel_reach(cfg: Config) -> float:
    """Largest distance (m) of a wheel's floor contact from the base origin (the full model at neutral)."""
    full = RobotModel.full(cfg.robot.urdf)
    full.update(full.neutral())
    return float(np.linalg.norm(full.wheel_contact_points()[:, :2], axis=1).max())


def still_base(base: np.ndarray, h: float, reach: float, speed: float, frames: int) -> np.ndarray:
    """(T − 1,) bool: transitions held still — in runs of at least ``frames`` over which every wheel contact
    of the base moves slower than ``speed`` on average, ``(|Δp| + reach·|Δψ|) / (frames·h) < speed`` across the
    ``frames`` centred on each transition (the decoder's ``s_off``: its wheels would neither steer nor roll
    for that; jitter and sway average out)."""
    T, w = len(base), max(frames, 1)
    if T < 2:
        return np.zeros(0, dtype=bool)
    span = min(w, T - 1)  # every window is ``span`` frames long, shifted inside the clip at its ends
    behind = np.clip(np.arange(T - 1) - span // 2, 0, T - 1 - span)
    ahead = behind + span
    span = span * h
    delta = base[ahead] - base[behind]
    mean_speed = (np.linalg.norm(delta[:, :2], axis=1) + reach * np.abs(delta[:, 2])) / span
    slow = np.pad(mean_speed < speed, w, mode="edge")  # a run at either end of the clip continues past it
    return binary_opening(slow, structure=np.ones(w, dtype=bool))[w:-w]


def robot_limits(robot: RobotModel, cfg: Config) -> RobotLimits:
    """Position and speed limits of the URDF, ``body_acc_max`` and the planner's twist bounds."""
    lower, upper = robot.position_limits()
    acceleration = np.full(NV, np.inf)
    acceleration[3:] = cfg.planner.toppra.body_acc_max
    return RobotLimits(lower, upper, robot.velocity_limits(), acceleration, np.array(cfg.planner.twist_max),
                       np.array(cfg.planner.accel_max))


class TrajectoryStage:
    """The stage for one config; task buffers and the solver are built once and reused per clip."""

    def __init__(self, cfg: Config, settings: TrajectoryConfig | None = None, robot: RobotModel | None = None):
        settings = settings or cfg.retarget.trajectory
        self.cfg, self.settings = cfg, settings
        self.robot = robot or RobotModel.ik(cfg.robot.urdf)
        weights = dict(zip((t.link for t in cfg.retarget.tasks), stage_weights(cfg, "stage2")))
        self.links = tuple(t.link for t in cfg.retarget.tasks)
        self.tasks = [FrameTask(link, *weights[link]) for link in self.links]
        self.batch = FrameTaskBatch(self.tasks, self.robot.nv)
        self.row_weights = np.concatenate([task.weights for task in self.tasks])
        self.limits = robot_limits(self.robot, cfg)
        self.wheel_reach = wheel_reach(cfg)
        admm = ADMMSettings(eps_primal=settings.eps_primal, eps_abs=settings.eps_primal, eps_rel=settings.eps_dual,
                            max_iter=settings.max_iter)
        self.solver = TrajectorySolver(settings.solver, admm, settings.fallback_solver, settings.ipm_max_iter)
        feasibility = cfg.feasibility
        self.region = SupportRegion.of(self.robot, feasibility.support_scale, settings.com_inset, settings.zmp_inset,
                                       feasibility.gravity, settings.balance_penalty) if settings.balance else None
        self.effort = EffortLimits.of(self.robot, settings.effort_margin, settings.effort_select,
                                      settings.effort_penalty) if settings.effort else None
        self.arms = ArmRows.of(cfg, self.links, settings.arm_yield_lead) if settings.arm_pass else None

    def frame_limits(self, h: float) -> RobotLimits:
        """The limits at frame period ``h``: joint speeds within the URDF's and within ``max_step`` per frame (the
        no-one-frame-jump rule of the evaluation, 0.3 rad; the arms' 10.5 rad/s allow 0.35 at 30 Hz)."""
        return dataclasses.replace(self.limits, velocity=np.minimum(self.limits.velocity, self.settings.max_step / h))

    def acceleration_weights(self, jacobian: np.ndarray) -> np.ndarray:
        """(21,) w_a: the body's from config; the base's ``k_j / (2π f_c)⁴`` with ``k_j`` the tasks' stiffness on
        that coordinate, the median over frames of ``diag(Jᵀ W J)`` (every task moves with the base), so the
        base follows the pelvis below the planner's cutoff only (module docstring)."""
        base = jacobian[:, :, :3]
        stiffness = np.median(np.einsum("nrc,r,nrc->nc", base, self.row_weights, base), axis=0)
        weights = np.full(NV, self.settings.acceleration_weight)
        weights[:3] = stiffness / (2.0 * np.pi * self.cfg.planner.toppra.base_cutoff_hz) ** 4
        return weights

    def _smoothing(self, override: np.ndarray, acceleration: np.ndarray) -> Smoothing:
        anchor = np.zeros((len(override), NV))
        anchor[:, 3:] = self.settings.anchor_weight
        anchor[:, TORSO_BLEND] += self.settings.gate_weight * override[:, None]
        jerk = np.zeros(NV)
        jerk[3:] = self.settings.jerk_weight
        return Smoothing(anchor, self.settings.levenberg, acceleration, jerk)

    def linearize(self, q: np.ndarray, targets: TargetSequence, known: Linearization | None = None) -> Linearization:
        """Stage-2 task residuals (N, 6L) and Jacobians (N, 6L, 21) at (N, 21) configurations (FK per frame);
        frames where ``q`` equals ``known.q`` are copied from it."""
        N, rows = len(q), TASK_ROWS * len(self.tasks)
        error, jacobian = np.zeros((N, rows)), np.zeros((N, rows, NV))
        frames = range(N)
        if known is not None:
            same = np.all(q == known.q, axis=1)
            error[same], jacobian[same] = known.error[same], known.jacobian[same]
            frames = np.flatnonzero(~same)
        for t in frames:
            for k, task in enumerate(self.tasks):
                task.set_target_arrays(targets.rotations[t, k], targets.positions[t, k])
            self.batch.read_targets()
            self.robot.update(q[t])
            self.batch.evaluate(self.robot, error[t], jacobian[t])
        return Linearization(q, error, jacobian)

    def task_errors(self, q: np.ndarray, targets: TargetSequence) -> np.ndarray:
        """(N, L, 2) position (m) and orientation (rad) error per task link."""
        error = self.linearize(q, targets).error
        return np.linalg.norm(error.reshape(len(q), -1, 2, 3), axis=-1)

    def window_data(self, lin: Linearization, arms: ArmState | None, anchor: np.ndarray, fixed: np.ndarray,
                    hold: np.ndarray | None = None, balance: BalanceLinearization | None = None) -> WindowData:
        """The window's task rows at ``lin`` — with the arm pass's re-rooted rows and weights (``arms``,
        :mod:`~r1opt.retarget.trajectory.arms`) — its anchor, fixed frames, held base and balance rows."""
        error, jacobian, weights = (lin.error, lin.jacobian, self.row_weights) if arms is None else \
            arms.rows(lin.error, lin.jacobian, self.row_weights)
        return WindowData(lin.q, error, jacobian, weights, anchor, fixed, hold, balance)

    def smoothed(self, q: np.ndarray, targets: TargetSequence, override: np.ndarray,
                 h: float) -> tuple[np.ndarray, np.ndarray, Linearization, ArmState | None]:
        """The QP's minimiser without its hard limits, linearised at ``q`` (one banded solve), the
        acceleration weights (:meth:`acceleration_weights`), the linearisation and the arm pass's state there."""
        lin = self.linearize(q, targets)
        acceleration = self.acceleration_weights(lin.jacobian)
        arms = None if self.arms is None else self.arms.state(lin.error, override)
        data = self.window_data(lin, arms, q, np.zeros((0, NV)))
        P, c = cost(data, self._smoothing(override, acceleration), h)
        return BandedCholesky(P).solve(-c).reshape(q.shape), acceleration, lin, arms

    def run(self, result: RetargetResult) -> TrajectoryResult:
        """Re-solve the per-frame IK's sequence (module docstring)."""
        start = time.perf_counter()
        if tuple(result.targets.link_names) != self.links:
            raise ValueError(f"trajectory stage: targets of links {result.targets.link_names}, expected {self.links}")
        h, settings = 1.0 / result.fps, self.settings
        q_ik = np.hstack([result.base_pose, result.joint_pos])
        q_ik[:, 2] = np.unwrap(q_ik[:, 2])
        override = result.gate.override
        toppra = self.cfg.planner.toppra
        smooth, acceleration, known, arms = self.smoothed(q_ik, result.targets, override, h)
        judged = np.hstack([  # the base as the planner filters it; the body by a second-order filter
            zero_phase_low_pass(smooth[:, :3], result.fps, toppra.base_cutoff_hz, toppra.base_filter_order),
            zero_phase_low_pass(smooth[:, 3:], result.fps, settings.retiming_cutoff_hz, 2)])
        need = required_slowdown(judged, h, self.frame_limits(h))
        hold = still_base(judged[:, :3], h, self.wheel_reach, self.cfg.planner.decoder.s_off,
                          int(round(settings.hold_min_s * result.fps))) if settings.hold_still_base else None
        slowdown = local_slowdown(need.per_frame, settings.speed_excess, toppra.max_slowdown, settings.retiming,
                                  max(int(round(settings.retiming_window_s * result.fps)), 1))
        s = path_times(slowdown)
        retimed = len(s) != len(q_ik) or not np.array_equal(s, np.arange(len(q_ik)))
        if retimed:
            targets = TargetSequence(result.targets.link_names, interpolate(result.targets.positions, s),
                                     interpolate_rotations(result.targets.rotations, s))
            q_ik, override, known = interpolate(q_ik, s), interpolate(override, s), None
            arms = None if arms is None else arms.resampled(s)
            hold = None if hold is None else nearest(np.r_[hold, hold[-1:]], s)[:-1]
        else:
            targets = result.targets
        q, counts = self._solve_windows(q_ik, targets, override, acceleration, h, known, arms, hold)
        errors = self.task_errors(q, targets)
        unbalanced, over_effort = self.violated_frames(q, h)
        seconds = time.perf_counter() - start
        report = TrajectoryReport(
            seconds, (len(s) - 1) / max(len(result.base_pose) - 1, 1), float(slowdown.max(initial=1.0)), need.ratio,
            f"{need.binding} (coordinate {need.coordinate}, frame {need.frame})",
            need.ratio / (1.0 + settings.speed_excess) <= toppra.max_slowdown,
            0 if hold is None else int(np.count_nonzero(hold)), *counts, self.limit_use(q, h), np.asarray(s, float),
            unbalanced, over_effort)
        return TrajectoryResult(_resampled(result, q, targets, errors, s, seconds), report)

    def _solve_windows(self, q_ik: np.ndarray, targets: TargetSequence, override: np.ndarray, acceleration: np.ndarray,
                       h: float, known: Linearization | None, arms: ArmState | None,
                       hold: np.ndarray | None) -> tuple[np.ndarray, tuple[int, ...]]:
        """Overlapping windows (module docstring); returns the sequence and (windows, QPs, iterations, fallbacks,
        failures)."""
        settings, M = self.settings, len(q_ik)
        q = q_ik.copy()  # solved frames are overwritten; the rest warm-start from the per-frame solution
        windows = solves = iterations = fallbacks = failures = 0
        begin = 0
        while True:
            end = min(begin + settings.window_frames, M)
            first = max(begin - FIXED_FRAMES, 0)
            frames = slice(first, end)
            fixed = q[first:begin]
            window_targets = TargetSequence(targets.link_names, targets.positions[frames], targets.rotations[frames])
            smoothing = self._smoothing(override[frames], acceleration)
            known_here = None if known is None else known.subset(frames)
            window = (q_ik[frames], fixed, window_targets, smoothing, h, known_here,
                      None if arms is None else arms.subset(frames), None if hold is None else hold[first:end - 1])
            q_lin, counts = self._gauss_newton(q[frames].copy(), *window)
            totals = (solves, iterations, fallbacks, failures)
            solves, iterations, fallbacks, failures = (a + b for a, b in zip(totals, counts))
            keep = end if end == M else end - settings.window_overlap
            q[begin:end] = q_lin[begin - first:]  # kept frames, and the overlap as the next window's warm start
            windows += 1
            if end == M:
                return q, (windows, solves, iterations, fallbacks, failures)
            begin = keep

    def _gauss_newton(self, q_lin: np.ndarray, anchor: np.ndarray, fixed: np.ndarray, targets: TargetSequence,
                      smoothing: Smoothing, h: float, known: Linearization | None = None,
                      arms: ArmState | None = None,
                      hold: np.ndarray | None = None) -> tuple[np.ndarray, tuple[int, ...]]:
        """``outer_iterations`` linearisations of one window — the first with the base rotation frozen, the
        next ones with the yaw term in its trust region ``δ 2^{1−k}`` at iteration ``k``
        (:func:`~r1opt.retarget.trajectory.problem.window_qp`) — and up to :data:`TWIST_ITERATIONS` more while the
        exact base twist breaks its bounds or the COM / ZMP its triangle (the yaw term and the balance rows are
        linearised, so a fast turn or a deep bend needs a few); with balance rows the body joints keep within a
        trust region ``δ_b 2^{1−k}`` of ``q̄`` too; the torque rows join from the first linearisation whose exact
        torques break a limit (a window within them pays one RNEA a frame). The balance and torque rows are
        elastic (module docstring), so a QP has a solution unless its hard rows have none; where the trust region
        keeps the QP from meeting them (or leaves it without a solution), it is solved again without the region.

        Skip rules (each leaves out QPs that cannot change the output's limits): where a QP after the first (the
        per-frame IK's point) leaves its own balance or torque rows violated, the window's best motion is out of
        the robot's balance or torques (a bend whose hands reach the floor) and they are no longer a reason to
        re-linearise; where the body's trust region was dropped at two linearisations in a row, the steps without it
        are not small (01_03, 05_06: 1–2.6 rad a linearisation) and re-linearising does not converge, so from then
        on only the exact twist is a reason to. Returns the window's sequence and (QPs, solver iterations,
        fallbacks, failures)."""
        settings, dual, region, limits = self.settings, None, self.region, self.frame_limits(h)
        solves = iterations = fallbacks = failures = 0
        torque_rows, fixed_rows, judged, untrusted = False, None, True, 0
        for iteration in range(settings.outer_iterations + TWIST_ITERATIONS):
            centroidal = BalanceLinearization.at(self.robot, q_lin) if region is not None else None
            tau = torques(self.robot, q_lin, h) if self.effort is not None and len(q_lin) >= 3 else None
            judged = judged and untrusted < 2  # balance and torques a reason to re-linearise (the skip rules)
            if iteration >= settings.outer_iterations and self._within(q_lin, centroidal if judged else None, h,
                                                                       len(fixed), tau if judged else None):
                break
            lin = self.linearize(q_lin, targets, known if iteration == 0 else None)
            data = self.window_data(lin, arms, anchor, fixed, hold, centroidal)
            fixed_rows = fixed_rows or limit_rows(data, limits, h, settings.limit_margin)  # the same every time
            shrink = 0.5 ** (iteration - 1)
            trust = settings.yaw_trust_region * shrink if iteration > 0 else None
            body = settings.body_trust_region * shrink if iteration > 0 and region is not None else None
            # torque rows from the first linearisation whose exact torques break a limit on, then in every QP
            torque_rows = torque_rows or (tau is not None and not effort_within(self.robot, q_lin, h, self.effort,
                                                                                len(fixed), tau))
            extra = (effort_rows(self.robot, q_lin, h, self.effort, len(fixed), tau),) if torque_rows else ()
            for box in (body, None)[:2 if body is not None else 1]:  # the QP, then without the body's trust region
                qp = window_qp(data, smoothing, limits, h, settings.limit_margin, trust, region, box, extra, fixed_rows)
                solution = self.solver.solve(qp, q_lin.ravel(), dual if iteration > 1 and box is body else None)
                solves, iterations = solves + 1, iterations + solution.iterations
                met = solution.ok and self._elastic_met(qp, solution.x)
                if met:
                    break
            if iteration > 0 and solution.ok and not met:
                judged = False  # the window's best motion breaks its balance or torque rows: not a reason any more
            untrusted = untrusted + 1 if body is not None and box is None else 0
            if box is not body:
                solution = dataclasses.replace(solution, y=None)  # its rows are not the next QP's
            fallbacks, failures = fallbacks + solution.fell_back, failures + (not solution.ok)
            if not solution.ok:
                break
            q_lin, dual = solution.x.reshape(q_lin.shape), solution.y
        return q_lin, (solves, iterations, fallbacks, failures)

    def _elastic_met(self, qp: SparseQP, x: np.ndarray) -> bool:
        """Every elastic row of ``qp`` within the solver's tolerance at ``x`` (twice ``eps_primal``)."""
        return float(np.max(qp.excess(x)[qp.elastic], initial=0.0)) <= 2.0 * self.settings.eps_primal

    def violated_frames(self, q: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Frames of (M, 21) configurations whose exact COM or ZMP is outside the support triangle (no inset:
        the screen's test) and whose torque on a body joint exceeds its effort limit (none where the stage has no
        such rows)."""
        none = np.zeros(0, dtype=int)
        if len(q) < 3:
            return none, none
        unbalanced = none
        if self.region is not None:
            lin = BalanceLinearization.at(self.robot, q)
            outside = self.region.distance(com_base(lin)) < 0.0
            outside[1:-1] |= self.region.distance(zmp_base(lin, h, self.region)) < 0.0
            unbalanced = np.flatnonzero(outside)
        over = none
        if self.effort is not None:
            over = np.flatnonzero(np.any(np.abs(torques(self.robot, q, h)) > self.effort.limit, axis=1)) + 1
        return unbalanced, over

    def _within(self, q: np.ndarray, centroidal: BalanceLinearization | None, h: float, fixed: int,
                tau: np.ndarray | None) -> bool:
        """The exact base twist and twist rate of (N, 21) configurations within their bounds, the COM and
        ZMP (``centroidal`` at ``q``) inside the support triangle and the torques ``tau`` at ``q`` (None: not
        checked) within theirs."""
        if len(q) < 3:
            return True
        ratios = limit_ratios(q, h, self.limits)
        within = bool(ratios["twist"].max() <= 1.0 and ratios["twist_rate"].max() <= 1.0)
        return (within and (centroidal is None or balance_within(centroidal, h, self.region, fixed)) and
                (tau is None or effort_within(self.robot, q, h, self.effort, fixed, tau)))

    def limit_use(self, q: np.ndarray, h: float) -> dict[str, float]:
        """Largest ``|value| / limit`` per kind over (M, 21) configurations (:func:`~r1opt.retarget.trajectory.
        timescale.limit_ratios`; position: the excess beyond the range)."""
        lim, body = self.limits, slice(3, None)
        use = {"position_excess": float(np.max(np.maximum(lim.lower[body] - q[:, body], q[:, body] - lim.upper[body]),
                                               initial=0.0))}
        order = ("velocity", "twist", "acceleration", "twist_rate")  # the report's
        ratios = limit_ratios(q, h, lim)
        return use | {kind: float(ratios[kind].max()) for kind in order if kind in ratios}


def _resampled(result: RetargetResult, q: np.ndarray, targets: TargetSequence, errors: np.ndarray, s: np.ndarray,
               seconds: float) -> RetargetResult:
    """``result`` with the stage's sequence; per-frame diagnostics of the IK read at the nearest source frame."""
    gate = result.gate
    gate = SquatGate(*(nearest(np.asarray(getattr(gate, f.name)), s) for f in dataclasses.fields(SquatGate)))
    timings = dict(result.timings, trajectory=seconds)
    return dataclasses.replace(
        result, base_pose=q[:, :3].copy(), joint_pos=q[:, 3:].copy(), targets=targets, gate=gate, task_errors=errors,
        iterations=nearest(result.iterations, s), fallbacks=nearest(result.fallbacks, s),
        yaw_corrections=nearest(result.yaw_corrections, s), seeded_arms=nearest(result.seeded_arms, s), timings=timings)


