"""Atomic writes, the restricted unpickler and the raw contract."""

from __future__ import annotations

import os
import pickle

import numpy as np
import pytest

from r1opt.io import ContractError, RawMotion, RawTargets, atomic_writer, load_raw, load_report, safe_loads, save_raw
from r1opt.io.pickles import UnsafePickleError


class _Exploit:
    def __reduce__(self):
        return (os.system, ("echo should-not-run",))


def _raw(T=4) -> RawMotion:
    rng = np.random.default_rng(0)
    targets = RawTargets(("base_link", "left_arm_link7"), rng.normal(size=(T, 2, 7)))
    return RawMotion(30.0, rng.normal(size=(T, 3)), rng.normal(size=(T, 18)), {"path": "x"}, {"solver": "proxsuite"},
                     targets)


def test_atomic_writer_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_writer(target) as f:
            f.write(b"half")
            raise RuntimeError("crash mid-write")
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["out.bin"]


def test_raw_round_trip(tmp_path):
    raw = _raw()
    save_raw(tmp_path / "a.pkl", raw)
    back = load_raw(tmp_path / "a.pkl")
    np.testing.assert_array_equal(back.joint_pos, raw.joint_pos)
    np.testing.assert_array_equal(back.targets.poses, raw.targets.poses)
    assert back.meta == raw.meta and back.source == raw.source and back.fps == 30.0


def test_restricted_unpickler_refuses_code():
    with pytest.raises(UnsafePickleError, match="posix.system|os.system|nt.system"):
        safe_loads(pickle.dumps({"x": _Exploit()}))
    arr = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(safe_loads(pickle.dumps({"a": arr}))["a"], arr)


@pytest.mark.parametrize("key, value, message", [
    ("joint_pos", np.zeros((4, 17)), r"key 'joint_pos': expected shape \(4, 18\)"),
    ("base_pose", np.full((4, 3), np.nan), r"key 'base_pose': expected finite values"),
    ("version", "r1opt.raw/99", r"key 'version'"),
    ("fps", 0.0, r"key 'fps': expected a positive number"),
])
def test_raw_contract_errors_name_file_and_key(tmp_path, key, value, message):
    data = _raw().to_dict()
    data[key] = value
    path = tmp_path / "bad.pkl"
    path.write_bytes(pickle.dumps(data))
    with pytest.raises(ContractError, match=r"bad\.pkl: " + message):
        load_raw(path)


def test_truncated_raw_file(tmp_path):
    path = tmp_path / "cut.pkl"
    path.write_bytes(pickle.dumps(_raw().to_dict())[:50])
    with pytest.raises(ContractError, match=r"cut\.pkl: not a readable raw pickle"):
        load_raw(path)


@pytest.mark.parametrize("text, message", [
    ('{"contract": "r1opt.feasibility/0", "status": "passed"}', r"key 'contract': expected 'r1opt.feasibility/1', "
                                                                 r"got 'r1opt.feasibility/0'"),
    ('[1, 2]', r"key 'contract': expected 'r1opt.feasibility/1', got 'a JSON list'"),
    ('{"contract": "r1opt.feasibility/1", "status": "maybe"}', r"key 'status': expected one of .*, got 'maybe'"),
])
def test_report_contract_errors_name_file_and_key(tmp_path, text, message):
    path = tmp_path / "bad.report.json"
    path.write_text(text)
    with pytest.raises(ContractError, match=r"bad\.report\.json: " + message):
        load_report(path)
