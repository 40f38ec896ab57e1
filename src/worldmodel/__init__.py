"""worldmodel -- the tested library under the companion book to H. Mellmann's thesis
*Ein anderes Modell der Welt* (HU Berlin, 2011).

Modules (one per topic; the book's page *The package* maps them to thesis sections):

``geometry``  rotations (2.3)-(2.6), homogeneous transforms (2.7)/(2.8), planar poses and
              odometry (A.2)-(A.5), atan2 (A.6)-(A.8)
``camera``    the pinhole camera of §2.1: projection (2.1), pixels -> rays (2.10)/(2.11),
              ground points (2.12)-(2.14), the horizon (2.2)
``reference`` §2.2: tilt and roll from reference objects (ball, corner, landmarks, neck)
``error_analysis``  §2.3: the error analysis of those methods
``exceptions``  the domain errors (horizon, behind the camera, no root, ...)
``intervals``   §3.4: boxes and unions of boxes, soft-cut, interval hull
``constraints`` §3.1–3.4: constraints, IK and Amb, BSCP, MCI (a package: ``sets``,
              ``measures``, ``propagation``)
``field``       chapter 4: the soccer fields as data, line landmarks (4.14)-(4.27)
``percepts``    §4.1: line and landmark percepts, the tolerances epsilon
``percept_constraints`` §4.1: percept constraints (4.1)-(4.30) as unions of boxes
``localization``  §4.2: odometry prediction, Algorithms 4/5, IDR, the constraint locator
``box_kernels``   §4.1-4.2 compiled: the constraint locator's step on box arrays (numba)
``particles``   §4.3.2: the Monte Carlo particle filter (``particle_kernels``: compiled)
``simulator``   §4.3.1: the abstract simulator; ``logs`` its log format
``experiments`` §4.3.2: the harness -- replay logs into locators, errors, coverage, times
``render``    §2.4: synthetic camera images of a scene, with their ground truth (OpenCV)
``walk``      §2.4: a walking robot whose joints lie -- true and joint-based camera poses
``perception``  §2.4: OpenCV detectors of ball, lines, corners, grid, goal posts, robots
``solver_comparison`` chapter 5.4, beyond the thesis: the package against Codac
``further_work`` chapter 5.2/5.3, beyond the thesis: inconsistency handling compared, and
              parameters found by differential evolution
``joint_models`` chapter 5.1, beyond the thesis: the ball's position with the pose in one
              constraint net, the camera tilt as an interval variable
``robots``    the robots of appendix B and their cameras
``roots``     root finding (A.1): the Newton iteration and the scipy-based solver
``plotting``  drawing helpers used by the book's figures and widgets
"""

from . import (  # noqa: F401  (plotting is imported on demand)
    box_kernels, camera, constraints, error_analysis, exceptions, experiments, field, geometry,
    intervals, localization, logs, particles, percept_constraints, percepts, perception,
    reference, render, robots, roots, simulator, walk,
)
from .camera import Camera, CameraIntrinsics, CameraPose
from .exceptions import BehindCameraError, HorizonError, NoRootError, NotDetectedError
from .geometry import Pose2D

__version__ = "0.1.0"

__all__ = [
    "box_kernels", "camera", "constraints", "error_analysis", "exceptions", "experiments",
    "field", "geometry", "intervals", "localization", "logs", "particles",
    "percept_constraints", "percepts", "perception", "reference", "render", "robots", "roots",
    "simulator", "walk",
    "Camera", "CameraIntrinsics", "CameraPose", "HorizonError", "BehindCameraError",
    "NoRootError", "NotDetectedError", "Pose2D",
]
