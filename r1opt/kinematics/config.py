"""The ``[robot]`` section: the project's own R1 Pro model files (``r1opt.kinematics``)."""

from __future__ import annotations

from r1opt.section import FilePath, Section


class RobotConfig(Section):
    """``[robot]``: the project's own R1 Pro model files; relative paths are resolved against the config file."""

    urdf: FilePath  # Pinocchio model (IK and full models are built from it)
    mjcf: FilePath  # MuJoCo model of the same robot (feasibility rollout, tracking, rendering)
    mesh_dir: FilePath | None = None  # official meshes (``<link>.STL``) for rendering, optional
