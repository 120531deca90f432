"""The tracking evaluation protocol (paper §11, qualitative PPO rollouts and the two ablations), as tables.

``python -m r1opt.track eval REF... -o DIR`` trains a policy per reference (``DIR/runs/<name>``; or loads
``--checkpoints``, one per reference), rolls it out once from frame 0 (:func:`~r1opt.track.train.play`) and the PD
replay of the same reference (:func:`~r1opt.track.train.play_pd`), and writes one table with the two side by side —
fall, steps, base position error, yaw error, joint RMSE, unloaded wheels — as ``DIR/eval.md`` and
``DIR/eval.json`` (atomically). ``--ablation TURN_REF`` adds the planner-and-contact ablation on a turning
reference, each interface replayed with the zero action (:data:`ABLATIONS`):

* ``stability layer`` — the BaseDecode interface as configured (reactive law, hysteresis, low-pass, rate
  limits), the PD replay;
* ``stability layer off`` — the same with the decoder's speed hysteresis (``s_on``, ``s_off`` → 2, 1 µm/s), the
  twist low-pass (cutoff 1 kHz) and the twist / steering / rolling rate limits (×10³) made inactive (the
  equivalent-steering choice stays: it is not a setting);
* ``direct 6-D`` — no planar base action: the reference's six steering and rolling commands straight to the
  servos (the direct wheel–steer interface at its zero action; the base is then open loop).

Each row reports the wheel-contact loss (mean unloaded wheels per step, ``‖f_i‖ < f_min``, and the share of steps
with a wheel unloaded), the largest base tilt, the base position error and whether it fell.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from r1opt.config import Config
from r1opt.errors import R1optError
from r1opt.io import Reference, atomic_write_bytes
from r1opt.track.env import NB, TrackingEnv

TABLE_JSON, TABLE_MD = "eval.json", "eval.md"


class EvalInputError(R1optError):
    """Arguments of ``eval`` that do not fit together (e.g. a checkpoint count that is not the reference count)."""


class DirectWheelEnv(TrackingEnv):
    """The direct wheel–steer interface at its zero action: each step the body servos take the next frame's
    reference joints (with the same servo feed-forward as the other rows) and the wheel servos the next frame's
    reference steering angles and rolling rates (the planner's commands, as the rollout layer sends them); no base
    feedback."""

    def command(self, actions: np.ndarray) -> None:
        ref = self.reference
        for i, data in enumerate(self.data):
            f = self.frame(i, ahead=1)
            self.write_ctrl(data, ref.joint_pos[f, :NB] + self.servo_offset[f], ref.steer_angle[f], ref.wheel_rate[f])


def stability_layer_off(config: Config) -> Config:
    """The config with the decoder's hysteresis, the twist low-pass and the rate limits made inactive."""
    planner, decoder = config.planner, config.planner.decoder
    decoder = decoder.replace(s_on=2e-6, s_off=1e-6, steer_rate_max=decoder.steer_rate_max * 1e3,
                              wheel_acc_max=decoder.wheel_acc_max * 1e3)
    planner = planner.replace(decoder=decoder, lpf_cutoff_hz=1e3, accel_max=[a * 1e3 for a in planner.accel_max])
    return config.replace(planner=planner)


@dataclass(frozen=True)
class Ablation:
    """One interface of the planner-and-contact ablation: its config and environment class."""

    name: str
    config: Callable[[Config], Config]
    env: type[TrackingEnv]


ABLATIONS = (Ablation("stability layer", lambda c: c, TrackingEnv),
             Ablation("stability layer off", stability_layer_off, TrackingEnv),
             Ablation("direct 6-D steer/wheel", lambda c: c, DirectWheelEnv))


def ablation_rows(reference: Reference, config: Config) -> list[dict]:
    """The PD replay of ``reference`` under each of :data:`ABLATIONS`."""
    from r1opt.track.train import play_pd

    return [{"interface": a.name, **play_pd(reference, a.config(config), a.env)} for a in ABLATIONS]


def reference_names(paths: list[Path]) -> list[str]:
    """File stems, made distinct by their position where two references share one."""
    stems = [p.stem for p in paths]
    return [f"{k}_{s}" if stems.count(s) > 1 else s for k, s in enumerate(stems)]


def evaluate(references: dict[str, Reference], config: Config, out_dir: Path, iterations: int, num_envs: int,
             seed: int = 0, checkpoints: list[Path] | None = None, ablation: Reference | None = None) -> dict:
    """Train (or take ``checkpoints``, in the order of ``references``) and play a policy per reference beside its PD
    replay; with ``ablation``, the ablation rows of that reference. Writes and returns the table."""
    from r1opt.track.train import play, play_pd, train

    if checkpoints is not None and len(checkpoints) != len(references):
        raise EvalInputError(f"--checkpoints: expected one per reference ({len(references)}), got {len(checkpoints)}")
    rows = []
    for k, (name, reference) in enumerate(references.items()):
        if checkpoints is None:
            run = out_dir / "runs" / name
            checkpoint = run / train(reference, config, run, iterations, num_envs, seed)["checkpoint"]
        else:
            checkpoint = checkpoints[k]
        rows.append({"reference": name, "frames": reference.num_frames, "pd": play_pd(reference, config),
                     "policy": play(reference, config, checkpoint)})
    table = {"iterations": None if checkpoints else iterations, "num_envs": None if checkpoints else num_envs,
             "seed": seed, "references": rows, "ablation": ablation_rows(ablation, config) if ablation else []}
    atomic_write_bytes(out_dir / TABLE_JSON, json.dumps(table, indent=2).encode())
    atomic_write_bytes(out_dir / TABLE_MD, markdown(table).encode())
    return table


def _cells(errors: dict) -> list[str]:
    return ["yes" if errors["fell"] else "no", str(errors["steps"]), f"{errors['base_position_error_m']['mean']:.4f}",
            f"{errors['yaw_error_rad']['mean']:.4f}", f"{errors['joint_rmse_rad']:.4f}",
            f"{errors['unloaded_wheels_mean']:.2f}"]


def markdown(table: dict) -> str:
    """The table as Markdown: one line per reference, PD replay and policy side by side; then the ablation."""
    columns = ["fell", "steps", "base err (m)", "yaw err (rad)", "joint RMSE (rad)", "unloaded wheels"]
    head = ["reference", "frames"] + [f"PD {c}" for c in columns] + [f"policy {c}" for c in columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in table["references"]:
        lines.append("| " + " | ".join([row["reference"], str(row["frames"])] + _cells(row["pd"])
                                       + _cells(row["policy"])) + " |")
    falls = sum(row["policy"]["fell"] for row in table["references"])
    lines.append(f"\nPolicy without a fall: {len(table['references']) - falls}/{len(table['references'])}; PD replay: "
                 f"{sum(not row['pd']['fell'] for row in table['references'])}/{len(table['references'])}.")
    if table["ablation"]:
        lines += ["", "| interface (zero action) | fell | steps | unloaded wheels (mean) | steps with a wheel "
                  "unloaded | max tilt (deg) | base err mean (m) | base err max (m) |", "|" + "---|" * 8]
        for row in table["ablation"]:
            lines.append(f"| {row['interface']} | {'yes' if row['fell'] else 'no'} | {row['steps']} | "
                         f"{row['unloaded_wheels_mean']:.2f} | {row['wheel_contact_loss_share']:.1%} | "
                         f"{row['max_tilt_deg']:.1f} | {row['base_position_error_m']['mean']:.4f} | "
                         f"{row['base_position_error_m']['max']:.4f} |")
    return "\n".join(lines) + "\n"
