"""Regenerate the book's thesis figures as files in figures/ (``make figures``).

The chapters compute the same figures when the book is built; this script writes them as
PNG files at the thesis' parameters for use outside the book (slides, the README). Every
figure comes from the package's own geometry.
"""

from __future__ import annotations

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")          # this script only writes files; the book's kernels are not affected

from worldmodel import plotting
from worldmodel.localization import percept_constraints
from worldmodel.vision import robots
from worldmodel.core.field import LineLandmark
from worldmodel.core.geometry import Pose2D
from worldmodel.localization.percepts import LinePercept, Tolerances


def main(out: pathlib.Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    figures = {
        "fig-2-2.png": lambda: plotting.draw_pinhole_model(point=(1.0, 0.35, 0.25), f=0.45),
        "fig-2-3.png": lambda: plotting.draw_frames_and_horizon(
            robots.AIBO_ERS7.camera(tilt=math.radians(20), roll=math.radians(5))),
        "explorer-2-1.png": lambda: plotting.camera_explorer_figure(
            robots.AIBO_ERS7.camera(tilt=math.radians(20)), (104.0, 120.0)),
        "fig-4-2.png": lambda: plotting.draw_line_landmark_geometry(
            LineLandmark.from_endpoints((-1500.0, 800.0), (1500.0, 2200.0)), Pose2D(300.0, -200.0, 0.6)),
        "fig-4-3.png": lambda: plotting.draw_line_local_view(
            LineLandmark.from_endpoints((-1500.0, 800.0), (1500.0, 2200.0)), Pose2D(300.0, -200.0, 0.6),
            seen=(-600.0, 900.0)),
        "fig-4-4.png": lambda: plotting.draw_line_constraint_region(
            LineLandmark(3.0, -0.3, -1.0, 2.0),
            percept_constraints.line_position_region(
                LinePercept(2.0, 0.0, 0.5, 1.0), LineLandmark(3.0, -0.3, -1.0, 2.0),
                Tolerances(line_d=0.2, line_d_relative=0.0, line_beta=0.1, line_t=0.2))),
    }
    for name, make in figures.items():
        fig = make()
        fig.savefig(out / name, dpi=110, bbox_inches="tight", metadata={"Software": None})
        matplotlib.pyplot.close(fig)
        print("wrote", out / name)


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "figures"))
