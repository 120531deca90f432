"""r1opt: retarget human motion capture onto the Galaxea R1 Pro and make it executable.

Stages (data flows one way): ``human`` → ``retarget`` → ``planner`` → ``feasibility`` → ``track``.
"""

__version__ = "0.1.0"
