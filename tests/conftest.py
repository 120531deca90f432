"""Shared fixtures: the project's config and robot models, and the reference data beside the checkout."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (r1opt.view): read once, when MuJoCo is first imported

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from r1opt.config import load_config  # noqa: E402
from r1opt.kinematics import RobotModel  # noqa: E402

# CI (CI=true) draws the same hypothesis examples every run, so a landing never depends on a lucky draw;
# local runs keep exploring new examples.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

SHARED = Path(__file__).resolve().parents[2] / "shared"
REFERENCE_URDF = SHARED / "models" / "r1pro" / "r1pro_2025.urdf"
CMU_BVH = SHARED / "motions" / "cmu_bvh"


@pytest.fixture(scope="session")
def cfg():
    return load_config()


@pytest.fixture(scope="session")
def ik_robot(cfg) -> RobotModel:
    return RobotModel.ik(cfg.robot.urdf)


@pytest.fixture(scope="session")
def full_robot(cfg) -> RobotModel:
    return RobotModel.full(cfg.robot.urdf)


@pytest.fixture(scope="session")
def reference_urdf() -> Path:
    if not REFERENCE_URDF.is_file():
        pytest.skip(f"reference R1 Pro URDF not found at {REFERENCE_URDF} (../shared is absent)")
    return REFERENCE_URDF
