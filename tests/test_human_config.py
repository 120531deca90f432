"""The [human] config section: complete canonical skeleton and joint maps, or a ConfigError naming the field."""

import numpy as np
import pytest
import tomli_w
import tomllib

from r1opt.config import DEFAULT_CONFIG, ConfigError, load_config
from r1opt.human import SMPLX_BODY_JOINTS


def _variant(tmp_path, edit):
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    edit(data["human"])
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_default_section_describes_an_adult_and_three_joint_maps(cfg):
    human = cfg.human
    assert human.target_fps == 30.0 and human.center is True and not any(human.canonical_beta)
    assert set(human.bvh_joint_maps) == {"cmu", "lafan1", "mixamo"}
    offsets = {n: np.array(v) for n, v in human.canonical_offsets.items()}
    assert np.linalg.norm(offsets["left_elbow"]) == pytest.approx(0.28)
    for name in SMPLX_BODY_JOINTS[1:]:  # left/right mirror images
        if name.startswith("left_"):
            np.testing.assert_allclose(offsets[name] * [1, -1, 1], offsets["right_" + name[5:]])


@pytest.mark.parametrize("edit, fragment", [
    (lambda h: h["canonical_offsets"].pop("head"), "human.canonical_offsets.*missing \\['head'\\]"),
    (lambda h: h["canonical_offsets"].update(head=[0.0, 0.1]), "human.canonical_offsets.*3-vector"),
    (lambda h: h["bvh_joint_maps"]["cmu"].pop("pelvis"), "human.bvh_joint_maps.*'cmu'.*pelvis"),
    (lambda h: h.update(standing_height_range=[2.0, 1.0]), "human.standing_height_range"),
    (lambda h: h.update(target_fps=0.0), "human.target_fps"),
    (lambda h: h.update(bvh_up_axis="w"), "human.bvh_up_axis"),
])
def test_bad_human_section_names_the_field(tmp_path, edit, fragment):
    with pytest.raises(ConfigError, match=fragment):
        load_config(_variant(tmp_path, edit))
