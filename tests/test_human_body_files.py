"""Body models as users hold them: official SMPL-X / SMPL-H ``.pkl`` (restricted unpickling) and folders by gender."""

from __future__ import annotations

import os
import pickle

import numpy as np
import pytest
from scipy import sparse

from r1opt.human import BODY_MODEL_ENV, HumanInputError, load_amass, load_body_model
from tests.test_human_smplx import CFG, make_body_model, make_clip


class _Placeholder:
    """Pickled, then renamed in the bytes to a global the loader must refuse."""


class _Exploit:
    def __reduce__(self):
        return (os.system, ("echo should-not-run",))


def write_official_pkl(npz_path, pkl_path, protocol=2):
    """The SMPL-X ``.pkl`` layout: the npz's arrays plus the other keys, ``J_regressor`` a CSC sparse matrix,
    under the module paths of the files written by Python 2 / old scipy (``scipy.sparse.csc``, ``numpy.core``)."""
    with np.load(npz_path) as npz:
        data = {key: npz[key] for key in npz.files}
    V, J = data["v_template"].shape[0], data["J_regressor"].shape[0]
    data.update(J_regressor=sparse.csc_matrix(data["J_regressor"]), weights=np.full((V, J), 1.0 / J),
                posedirs=np.zeros((V, 3, 9 * (J - 1))), f=np.zeros((2, 3), dtype=np.uint32),
                joint2num=np.array([0, 1]), part2num=np.array([0]), hands_meanl=np.zeros(45), hands_meanr=np.zeros(45))
    blob = pickle.dumps(data, protocol=protocol)
    renamed = ((b"scipy.sparse._csc", b"scipy.sparse.csc"), (b"numpy._core.multiarray", b"numpy.core.multiarray"))
    for new, old in renamed:
        blob = blob.replace(new, old)
    pkl_path.parent.mkdir(parents=True, exist_ok=True)
    pkl_path.write_bytes(blob)
    return pkl_path


@pytest.mark.parametrize("protocol", [0, 2])
def test_official_pkl_gives_the_npz_model_and_the_same_motion(tmp_path, protocol):
    npz = make_body_model(tmp_path / "SMPLX_NEUTRAL.npz")
    pkl = write_official_pkl(npz, tmp_path / "SMPLX_NEUTRAL.pkl", protocol)
    assert b"scipy.sparse.csc\n" in pkl.read_bytes()
    a, b = load_body_model(npz), load_body_model(pkl)
    np.testing.assert_allclose(a.joint_template, b.joint_template, rtol=1e-12, atol=1e-15)  # dense vs CSC product
    np.testing.assert_allclose(a.joint_shapedirs, b.joint_shapedirs, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(a.parents, b.parents)
    clip = make_clip(tmp_path / "clip.npz")[0]
    np.testing.assert_allclose(load_amass(clip, CFG, npz).positions, load_amass(clip, CFG, pkl).positions, atol=1e-12)


def _renamed(tmp_path, name, module_and_class: bytes):
    blob = pickle.dumps({"v_template": _Placeholder()}, protocol=2)
    blob = blob.replace(f"{__name__}\n_Placeholder".encode(), module_and_class)
    (tmp_path / name).write_bytes(blob)
    return tmp_path / name


def test_pkl_with_chumpy_or_code_is_refused_without_running_it(tmp_path, capfd):
    with pytest.raises(HumanInputError, match=r"chumpy.pkl: field '<file>'.*chumpy object chumpy.ch.Ch.*clean_ch"):
        load_body_model(_renamed(tmp_path, "chumpy.pkl", b"chumpy.ch\nCh"))
    with pytest.raises(HumanInputError, match=r"pandas.pkl: .*refusing to load global pandas.DataFrame"):
        load_body_model(_renamed(tmp_path, "pandas.pkl", b"pandas\nDataFrame"))
    (tmp_path / "exploit.pkl").write_bytes(pickle.dumps({"v_template": _Exploit()}, protocol=0))
    with pytest.raises(HumanInputError, match="refusing to load global (posix|os|nt).system"):
        load_body_model(tmp_path / "exploit.pkl")
    assert "should-not-run" not in capfd.readouterr().out
    (tmp_path / "list.pkl").write_bytes(pickle.dumps([1, 2]))
    with pytest.raises(HumanInputError, match="list.pkl: field '<file>': expected a pickled dict"):
        load_body_model(tmp_path / "list.pkl")
    (tmp_path / "nokey.pkl").write_bytes(pickle.dumps({"v_template": np.zeros((3, 3))}))
    with pytest.raises(HumanInputError, match="nokey.pkl: field 'shapedirs': expected present, got missing"):
        load_body_model(tmp_path / "nokey.pkl")


def _gendered_clip(path, gender, width=165):
    clip = make_clip(path, width=width)[0]
    with np.load(clip) as npz:
        data = dict(npz)
    np.savez(clip, **dict(data, gender=np.str_(gender)))
    return clip


def test_folder_picks_the_clip_gender_in_the_official_layouts(tmp_path, monkeypatch):
    models = tmp_path / "body_models"
    make_body_model(tmp_path / "n.npz", seed=0)
    neutral = write_official_pkl(tmp_path / "n.npz", models / "smplx" / "SMPLX_NEUTRAL.pkl")  # GMR's layout
    models.mkdir(exist_ok=True)
    female = make_body_model(models / "SMPLX_FEMALE.npz", seed=5)
    smplh_male = models / "smplh" / "male"
    smplh_male.mkdir(parents=True)
    make_body_model(smplh_male / "model.npz", num_joints=52, seed=7)  # AMASS's SMPL+H layout
    cases = {"neutral": neutral, "unknown": neutral, "Female": female}
    for gender, expected in cases.items():
        motion = load_amass(_gendered_clip(tmp_path / f"{gender}.npz", gender), CFG, models)
        assert motion.source["body_model"] == str(expected)
    smplh = load_amass(_gendered_clip(tmp_path / "h.npz", "male", width=156), CFG, models)
    assert smplh.source["body_model"] == str(smplh_male / "model.npz")
    monkeypatch.setenv(BODY_MODEL_ENV, str(models))
    assert load_amass(tmp_path / "Female.npz", CFG).source["body_model"] == str(female)


def test_folder_without_the_gender_names_what_is_missing(tmp_path):
    make_body_model(tmp_path / "SMPLX_NEUTRAL.npz")
    clip = _gendered_clip(tmp_path / "m.npz", "male")
    with pytest.raises(HumanInputError, match=r"field '--body-model': expected the SMPL-X male body model for "
                                              r".*m.npz.*SMPLX_MALE.npz, smplx/SMPLX_MALE.npz, SMPLX_MALE.pkl"):
        load_amass(clip, CFG, tmp_path)
    with pytest.raises(HumanInputError, match="field 'gender': expected one of"):
        load_amass(_gendered_clip(tmp_path / "x.npz", "robot"), CFG, tmp_path)
    with pytest.raises(HumanInputError, match="a folder is searched per clip"):
        load_body_model(tmp_path)
