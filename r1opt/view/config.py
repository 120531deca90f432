"""The ``[view]`` section: offscreen rendering of robot and human (``r1opt.view``)."""

from __future__ import annotations

from pydantic import Field

from r1opt.section import RGB8, RGBA, Section


class ViewConfig(Section):
    """``[view]``: offscreen rendering of robot and human (``r1opt.view``): image, camera, overlay geometry."""

    width: int = Field(ge=16, le=4096)  # px of one rendered frame (one cell of a contact sheet)
    height: int = Field(ge=16, le=4096)
    fps: float = Field(gt=0.0)  # video frame rate; frames are picked from the clip by time
    multisamples: int = Field(ge=0, le=16)  # offscreen MSAA samples (0: fastest on a software renderer)
    primitive_slices: int = Field(ge=3)  # tessellation of spheres, capsules, cylinders (MuJoCo vis.quality.numslices)
    primitive_stacks: int = Field(ge=1)  # (vis.quality.numstacks)
    camera_distance: float = Field(gt=0.0)  # m from the look-at point, which follows the base
    camera_elevation: float = Field(ge=-90.0, le=90.0)  # deg (negative: looking down)
    camera_azimuth: float  # deg, world frame (fixed: the base moves through a still view direction)
    lookat_height: float = Field(ge=0.0)  # m above the floor of the followed point
    headlight_ambient: float = Field(ge=0.0, le=1.0)  # the camera's headlight (the MJCF's sun points straight down)
    headlight_diffuse: float = Field(ge=0.0, le=1.0)
    human_offset: float  # m along the camera's right: the human skeleton beside the robot (0: overlaid)
    bone_radius: float = Field(gt=0.0)  # m
    joint_radius: float = Field(gt=0.0)  # m
    triad_length: float = Field(gt=0.0)  # m, each axis of a target triad
    triad_radius: float = Field(gt=0.0)  # m
    squat_marker_radius: float = Field(gt=0.0)  # m
    squat_marker_height: float = Field(ge=0.0)  # m above the base origin
    human_rgba: RGBA  # bones
    joint_rgba: RGBA  # human joints
    squat_rgba: RGBA  # the marker shown while the squat gate ρ > 0
    text_rgb: RGB8  # frame index / time label, 0–255
    font_size: int = Field(ge=6)  # px of the label at [view] height (scaled with the rendered height)
