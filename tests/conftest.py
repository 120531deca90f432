"""Shared fixtures: the project's config and robot models, and the reference data beside the checkout."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (r1opt.view): read once, when MuJoCo is first imported

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from r1opt.config import load_config  # noqa: E402
from r1opt.kinematics import RobotModel  # noqa: E402

pytest_plugins = ["pytester"]  # tests/test_ci_rules.py runs pytest on small test files


def in_ci() -> bool:
    """``CI`` set to anything but empty / 0 / false / no."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")

# CI (CI=true) draws the same hypothesis examples every run, so a landing never depends on a lucky draw;
# local runs keep exploring new examples.
settings.register_profile("ci", derandomize=True, print_blob=True)
if in_ci():
    settings.load_profile("ci")

#: skip reasons that are failures under CI: the reference data beside the checkout and the optional extras
#: (``.ci/run`` installs every extra), so a clone without ../shared or without ray is not green in CI
CI_REQUIRED = ("../shared", "(optional extra")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under CI, a skip whose reason names something CI must have (:data:`CI_REQUIRED`) is a failure."""
    outcome = yield
    report = outcome.get_result()
    if not (report.skipped and in_ci() and isinstance(report.longrepr, tuple)):
        return
    reason = str(report.longrepr[2])
    if any(marker in reason for marker in CI_REQUIRED):
        report.outcome = "failed"
        report.longrepr = f"CI=true: this test must run in CI, but it skipped: {reason}"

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
