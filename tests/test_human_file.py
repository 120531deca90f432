"""The human .npz contract: exact round trip, and every bad file gives one clear HumanInputError."""

import io
import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from r1opt.human import HUMAN_VERSION, HumanInputError, load_human, make_demo_motion, save_human


@pytest.fixture(scope="module")
def motion():
    return make_demo_motion(fps=10.0, seconds=2.0)


def _arrays(motion):
    return {"version": np.str_(HUMAN_VERSION), "fps": np.float64(motion.fps),
            "joint_names": np.array(motion.joint_names), "positions": motion.positions,
            "rotations": motion.rotations, "source_json": np.str_(json.dumps(motion.source))}


def _write(path, arrays):
    np.savez(path, **arrays)
    return path


def test_round_trip_is_exact(tmp_path, motion):
    path = tmp_path / "sub" / "human.npz"
    save_human(path, motion)
    back = load_human(path)
    assert back.joint_names == motion.joint_names and back.fps == motion.fps
    np.testing.assert_array_equal(back.positions, motion.positions)
    np.testing.assert_allclose(back.rotations, motion.rotations, atol=1e-15)
    assert back.source == motion.source
    assert [p.name for p in path.parent.iterdir()] == ["human.npz"]  # no temp file left behind


@pytest.mark.parametrize("key, value, fragment", [
    ("positions", None, "'positions': expected present"),
    ("fps", np.float64(0.0), "'fps': expected a frame rate"),
    ("fps", np.float64(np.nan), "'fps'"),
    ("version", np.str_("r1opt.human/0"), "'version'"),
    ("joint_names", np.array(["a", "a"]), "'joint_names'"),
    ("source_json", np.str_("{not json"), "'source_json'"),
    ("source_json", np.str_("[1, 2]"), "'source_json': expected a JSON object"),
])
def test_bad_fields_name_the_file_and_field(tmp_path, motion, key, value, fragment):
    arrays = _arrays(motion)
    if value is None:
        del arrays[key]
    else:
        arrays[key] = value
    path = _write(tmp_path / "bad.npz", arrays)
    with pytest.raises(HumanInputError, match=fragment) as info:
        load_human(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("mutate, fragment", [
    (lambda a: a.update(positions=a["positions"][:0], rotations=a["rotations"][:0]), "'positions'"),
    (lambda a: a.update(positions=a["positions"][:, :5]), "'positions'"),
    (lambda a: a.__setitem__("positions", np.where(np.arange(3) == 1, np.nan, a["positions"])), "finite"),
    (lambda a: a.__setitem__("rotations", np.full_like(a["rotations"], np.inf)), "'rotations'"),
    (lambda a: a.__setitem__("rotations", a["rotations"] * 2.0), "unit quaternions"),
    (lambda a: a.__setitem__("rotations", a["rotations"][:-1]), "'rotations'"),
])
def test_bad_arrays_are_refused(tmp_path, motion, mutate, fragment):
    arrays = _arrays(motion)
    mutate(arrays)
    path = _write(tmp_path / "bad.npz", arrays)
    with pytest.raises(HumanInputError, match=fragment):
        load_human(path)


def test_pickled_object_arrays_are_never_unpickled(tmp_path, motion):
    arrays = _arrays(motion)
    arrays["source_json"] = np.array([{"evil": 1}], dtype=object)
    path = _write(tmp_path / "obj.npz", arrays)
    with pytest.raises(HumanInputError, match="'<file>'"):
        load_human(path)


def test_missing_and_npy_files(tmp_path):
    with pytest.raises(HumanInputError, match="no such file"):
        load_human(tmp_path / "absent.npz")
    np.save(tmp_path / "a.npy", np.zeros(3))
    with pytest.raises(HumanInputError, match="an .npz archive"):
        load_human(tmp_path / "a.npy")


def _valid_bytes() -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **_arrays(make_demo_motion(fps=10.0, seconds=1.0)))
    return buffer.getvalue()


VALID = _valid_bytes()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, len(VALID) - 1), flips=st.lists(st.tuples(st.integers(0, len(VALID) - 1),
                                                                   st.integers(1, 255)), max_size=4))
def test_fuzzed_files_always_give_the_clear_error(tmp_path, cut, flips):
    """Truncated or bit-flipped archives: either a valid motion or HumanInputError, never another crash."""
    data = bytearray(VALID[:cut] if not flips else VALID)
    for pos, xor in flips:
        if pos < len(data):
            data[pos] ^= xor
    path = tmp_path / "fuzz.npz"
    path.write_bytes(bytes(data))
    try:
        load_human(path)
    except HumanInputError as exc:
        assert str(path) in str(exc)


def test_zip_without_arrays_is_refused(tmp_path):
    path = tmp_path / "empty.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("notes.txt", "hello")
    with pytest.raises(HumanInputError, match="'version': expected present"):
        load_human(path)
