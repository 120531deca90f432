"""``python -m r1opt.human``: writes the contract, prints the summary, fails cleanly without writing."""

import numpy as np

from r1opt.human import load_human
from r1opt.human.__main__ import main


def test_demo_clip_is_written_with_a_summary(tmp_path, capsys):
    out = tmp_path / "human.npz"
    assert main(["demo", "-o", str(out), "--fps", "15"]) == 0
    printed = capsys.readouterr().out
    motion = load_human(out)
    assert motion.fps == 15.0 and f"frames {motion.num_frames}" in printed
    for word in ("fps 15.000", "duration", "height", "source demo"):
        assert word in printed
    np.testing.assert_allclose(motion.positions[0, 0], 0.0, atol=1e-12)


def test_no_center_keeps_the_pelvis_height_and_human_npz_round_trips(tmp_path, capsys):
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    assert main(["demo", "-o", str(first), "--no-center"]) == 0
    assert load_human(first).positions[0, 0, 2] > 0.9
    assert main([str(first), "-o", str(second), "--no-center"]) == 0  # a human .npz is an input too
    np.testing.assert_allclose(load_human(second).positions, load_human(first).positions, atol=1e-12)


def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "clip.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{")
    out = tmp_path / "out.npz"
    assert main([str(bad), "-o", str(out)]) == 2
    assert "clip.bvh: field" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]
    assert main([str(tmp_path / "clip.txt"), "-o", str(out)]) == 2
