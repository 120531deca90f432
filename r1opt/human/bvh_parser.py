"""A small BVH reader: the HIERARCHY (joints, offsets, channels, End Sites) and the MOTION table.

Grammar (whitespace separated tokens)::

    HIERARCHY ROOT name { OFFSET x y z CHANNELS n c1..cn (JOINT name { ... })* (End Site { OFFSET x y z })? }
    MOTION Frames: F Frame Time: dt  v_1 ... v_(F·C)

End Sites become channel-less leaf nodes named ``<parent>_End`` (they carry the head top, finger and
toe tips). Every malformed, truncated or non-finite input raises :class:`HumanInputError` naming the
file, the field and what was expected. The parser is iterative (no recursion), so deep nesting cannot
exhaust the stack.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from r1opt.errors import one_line
from r1opt.human.errors import HumanInputError, require, require_frame_rate
from r1opt.human.skeleton import chain_fk, euler_to_wxyz, wxyz_to_matrices

_ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
_POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
_MAX_JOINTS = 1024
_MOTION = re.compile(r"(?<!\S)MOTION(?!\S)")  # the keyword as a whole token


@dataclass(frozen=True)
class BvhClip:
    """A parsed BVH file: tree (parents precede children), rest offsets, channels and the motion table."""

    path: Path
    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray             # (J, 3) file units, from the parent
    channels: tuple[tuple[str, ...], ...]
    frame_time: float               # s
    motion: np.ndarray              # (F, C) channel values, degrees for rotations

    @property
    def num_frames(self) -> int:
        return self.motion.shape[0]

    def rest_positions(self) -> np.ndarray:
        """Joint positions (J, 3) of the zero-channel pose, root at the origin (file units)."""
        J = len(self.names)
        return chain_fk(np.tile(np.eye(3), (1, J, 1, 1)), self.offsets, np.zeros((1, 3)), self.parents)[0][0]

    @cached_property
    def _channel_layout(self) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], tuple[np.ndarray, ...]]:
        """Rotation channels grouped by Euler order (``order -> (joints, (n, k) columns)``) and the position
        channels as ``(joints, axes, columns)``."""
        rotations: dict[str, tuple[list[int], list[list[int]]]] = {}
        positions: tuple[list[int], list[int], list[int]] = ([], [], [])
        column = 0
        for j, chans in enumerate(self.channels):
            rot = [i for i, c in enumerate(chans) if c in _ROTATION_CHANNELS]
            if rot:
                joints, columns = rotations.setdefault("".join(chans[i][0] for i in rot), ([], []))
                joints.append(j)
                columns.append([column + i for i in rot])
            for i, c in enumerate(chans):
                if c in _POSITION_CHANNELS:
                    for part, value in zip(positions, (j, _POSITION_CHANNELS.index(c), column + i)):
                        part.append(value)
            column += len(chans)
        groups = {order: (np.array(joints), np.array(columns)) for order, (joints, columns) in rotations.items()}
        return groups, tuple(np.array(part, dtype=int) for part in positions)

    def forward_kinematics(self, frames: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Positions (F, J, 3) in file units and global rotations (F, J, 3, 3) of every frame (or of ``frames``).

        Local rotation of a joint: its rotation channels in file order as *intrinsic* rotations
        (``Zrotation Yrotation Xrotation`` = R_z·R_y·R_x); local translation: offset + position channels.
        Vectorised over frames and joints: one conversion per Euler order in the file.
        """
        motion = self.motion if frames is None else self.motion[frames]
        F, J = motion.shape[0], len(self.names)
        groups, (pos_joints, pos_axes, pos_columns) = self._channel_layout
        local = np.tile(np.eye(3), (F, J, 1, 1))
        for order, (joints, columns) in groups.items():
            local[:, joints] = wxyz_to_matrices(euler_to_wxyz(order, motion[:, columns]))
        translation = np.broadcast_to(self.offsets, (F, J, 3)).copy()
        translation[:, pos_joints, pos_axes] += motion[:, pos_columns]
        return chain_fk(local, translation, translation[:, 0], self.parents)


class _Tokens:
    """Whitespace tokens with a cursor; ``take`` raises the clear error at end of file."""

    def __init__(self, path: Path, text: str, more: list[str]) -> None:
        self.path, self.items, self.pos = path, text.split() + more, 0

    def take(self, field: str, expected: str) -> str:
        require(self.pos < len(self.items), self.path, field, expected, "end of file (truncated)")
        self.pos += 1
        return self.items[self.pos - 1]

    def expect(self, word: str, field: str) -> None:
        got = self.take(field, repr(word))
        require(got == word, self.path, field, repr(word), repr(got))

    def number(self, field: str) -> float:
        token = self.take(field, "a number")
        try:
            value = float(token)
        except ValueError:
            raise HumanInputError(f"{self.path}: field '{one_line(field, 80)}': expected a number, "
                                  f"got {one_line(repr(token), 60)}") from None
        require(np.isfinite(value), self.path, field, "a finite number", token)
        return value


def _read_node(tok: _Tokens, label: str, end_site: bool) -> tuple[list[float], tuple[str, ...]]:
    """``{ OFFSET x y z [CHANNELS n c1..cn]`` of one joint (End Sites have no channels)."""
    tok.expect("{", label)
    tok.expect("OFFSET", f"{label}.OFFSET")
    offset = [tok.number(f"{label}.OFFSET") for _ in range(3)]
    if end_site:
        return offset, ()
    tok.expect("CHANNELS", f"{label}.CHANNELS")
    count = tok.number(f"{label}.CHANNELS")
    require(count in range(0, 7), tok.path, f"{label}.CHANNELS", "a channel count 0..6", count)
    chans = tuple(tok.take(f"{label}.CHANNELS", "a channel name") for _ in range(int(count)))
    known = _ROTATION_CHANNELS + _POSITION_CHANNELS
    bad = [c for c in chans if c not in known]
    require(not bad and len(set(chans)) == len(chans), tok.path, f"{label}.CHANNELS",
            f"distinct names from {known}", bad or chans)
    return offset, chans


def _read_hierarchy(tok: _Tokens):
    """Joints in file order (parents first): names, parents, offsets (J, 3), channels."""
    names, parents, offsets, channels = [], [], [], []
    tok.expect("HIERARCHY", "HIERARCHY")
    tok.expect("ROOT", "ROOT")
    pending = (tok.take("ROOT", "a joint name"), -1, False)  # (label, parent, is an End Site)
    open_blocks: list[int] = []
    while True:
        label, parent, end_site = pending
        require(len(names) < _MAX_JOINTS, tok.path, "HIERARCHY", f"at most {_MAX_JOINTS} joints", "more")
        offset, chans = _read_node(tok, label, end_site)
        names.append(label)
        parents.append(parent)
        offsets.append(offset)
        channels.append(chans)
        open_blocks.append(len(names) - 1)
        pending = None
        while pending is None:  # the next child of the innermost open block, or close blocks
            word = tok.take("HIERARCHY", "'JOINT', 'End Site' or '}'")
            if word == "JOINT" and not end_site:
                pending = (tok.take("JOINT", "a joint name"), open_blocks[-1], False)
            elif word == "End" and not end_site:
                tok.expect("Site", "End Site")
                pending = (f"{names[open_blocks[-1]]}_End", open_blocks[-1], True)
            elif word == "}":
                open_blocks.pop()
                if not open_blocks:
                    return names, parents, np.array(offsets), channels
                end_site = False  # End Sites have no children: the block now innermost is a joint
            else:
                raise HumanInputError(f"{tok.path}: field 'HIERARCHY': expected 'JOINT', 'End Site' or '}}' "
                                      f"inside {one_line(repr(names[open_blocks[-1]]), 60)}, "
                                      f"got {one_line(repr(word), 60)}")


def _read_motion(tok: _Tokens, table: str, num_channels: int) -> tuple[float, np.ndarray]:
    """``MOTION Frames: F Frame Time: dt`` from ``tok`` (nothing else left in it), then the ``table`` text."""
    tok.expect("MOTION", "MOTION")
    tok.expect("Frames:", "Frames")
    frames = tok.number("Frames")
    require(frames == int(frames) and frames >= 1, tok.path, "Frames", "a frame count >= 1", frames)
    tok.expect("Frame", "Frame Time")
    tok.expect("Time:", "Frame Time")
    frame_time = tok.number("Frame Time")
    require(frame_time > 0, tok.path, "Frame Time", "a positive frame time (s)", frame_time)
    require_frame_rate(1.0 / frame_time, tok.path, "Frame Time")
    try:
        values = np.fromstring(table, sep=" ")  # C-speed parse of the whole table (any whitespace)
    except ValueError:
        raise HumanInputError(f"{tok.path}: field 'MOTION': expected numbers, got a non-numeric value") from None
    expected = int(frames) * num_channels
    require(values.size == expected, tok.path, "MOTION", f"{int(frames)} frames x {num_channels} channels = "
            f"{expected} values", f"{values.size} values (truncated or malformed)")
    require(bool(np.isfinite(values).all()), tok.path, "MOTION", "finite channel values", "NaN or inf")
    return frame_time, values.reshape(int(frames), num_channels)


def read_bvh(path: str | Path) -> BvhClip:
    """Parse a BVH file; raises :class:`HumanInputError` for unreadable, malformed or truncated files."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise HumanInputError(f"{path}: field '<file>': expected an existing file, got no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise HumanInputError(f"{path}: field '<file>': expected a readable text BVH file, got "
                              f"{type(exc).__name__}: {one_line(exc, 120)}") from None
    # the hierarchy and the six tokens "MOTION Frames: F Frame Time: dt" as tokens, the table as one string
    found = _MOTION.search(text)
    head = text if found is None else text[:found.start()]
    tail = [] if found is None else text[found.start():].split(maxsplit=6)
    tok = _Tokens(path, head, tail[:6])
    names, parents, offsets, channels = _read_hierarchy(tok)
    require(len(set(names)) == len(names), path, "HIERARCHY", "unique joint names",
            sorted({n for n in names if names.count(n) > 1}))
    frame_time, motion = _read_motion(tok, tail[6] if len(tail) > 6 else "", sum(len(c) for c in channels))
    return BvhClip(path=path, names=tuple(names), parents=tuple(parents), offsets=offsets,
                   channels=tuple(channels), frame_time=frame_time, motion=motion)
