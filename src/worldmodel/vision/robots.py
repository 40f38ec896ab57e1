"""The three robots of thesis appendix B as data, and the cameras derived from them.

The specification tables B.1-B.3 are reproduced field by field in :data:`AIBO_ERS7`,
:data:`NAO_V3` and :data:`A_SERIES`. The camera intrinsics the rest of the package uses come
from these specs: focal lengths in pixels from the resolution and the opening angles
(:meth:`worldmodel.vision.camera.CameraIntrinsics.from_fov`).

Two values are *not* in the thesis and are marked as such (``source`` of the field):

* the Nao's camera height, needed to place its camera; 460 mm is assumed (a standing Nao
  with slightly bent knees; the thesis gives only the robot's size, 58 cm);
* the A-series' opening angles are printed as "x°" in table B.3 (the robot takes
  interchangeable lenses), so :meth:`RobotSpec.intrinsics` needs them passed explicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from worldmodel.core import validation as v
from worldmodel.vision.camera import (
    MAX_PIXELS, Camera, CameraIntrinsics, CameraPose,
)

__all__ = ["RobotSpec", "AIBO_ERS7", "NAO_V3", "A_SERIES", "ROBOTS", "get_robot"]


@dataclass(frozen=True, repr=False)
class RobotSpec:
    """One robot's entry of appendix B (tables B.1-B.3).

    Angles are stored in degrees as the tables print them; ``None`` where the thesis gives no
    value. ``notes`` records where a value comes from or why it is doubtful.

    Parameters
    ----------
    key : str
        Short name to look the robot up by (:func:`get_robot`), non-empty.
    name : str
        The robot's name.
    maker : str
        Its maker.
    resolution : tuple of int
        Camera resolution ``(width, height)``, pixels, each in [1, ``MAX_PIXELS``].
    fps : float
        Camera frame rate, frames per second, > 0.
    fov_h_deg, fov_v_deg : float or None
        Horizontal and vertical opening angles of the camera, degrees, in (0, 180); ``None``
        where the table gives none.
    system : str
        Operating system.
    cpu : str
        Processor.
    ram : str
        Memory.
    dof : int
        Degrees of freedom, >= 0.
    size_cm : float or None
        Size of the robot, cm, > 0; ``None`` if not given.
    weight_kg : float
        Weight, kg, > 0.
    camera_height_mm : float or None
        Typical camera height above the ground, mm, > 0; ``None`` if not known.
    table : str
        The thesis table the entry reproduces (``"B.1"`` ...).
    notes : dict of str to str, optional
        Where a value comes from or why it is doubtful, by field name.

    Raises
    ------
    ValueError
        If a field is of the wrong type or out of range (named in the message), or ``notes`` is
        not a dict of strings.
    """

    key: str
    name: str
    maker: str
    resolution: tuple[int, int]
    fps: float
    fov_h_deg: float | None
    fov_v_deg: float | None
    system: str
    cpu: str
    ram: str
    dof: int
    size_cm: float | None
    weight_kg: float
    camera_height_mm: float | None
    table: str
    notes: dict[str, str] = field(default_factory=dict)

    def __repr__(self) -> str:
        # short, so that signatures with a robot as default stay readable (help(World))
        w, h = self.resolution
        return f"RobotSpec({self.key!r}: {self.name}, camera {w} x {h} px)"

    def __post_init__(self) -> None:
        for name in ("key", "name", "maker", "system", "cpu", "ram", "table"):
            v.text(name, getattr(self, name), nonempty=name == "key")
        w, h = v.pair("resolution", self.resolution, "a pair (width, height) of pixels")
        object.__setattr__(self, "resolution",
                           (v.integer("resolution[0]", w, minimum=1, maximum=MAX_PIXELS),
                            v.integer("resolution[1]", h, minimum=1, maximum=MAX_PIXELS)))
        object.__setattr__(self, "fps", v.positive_scalar("fps", self.fps))
        for name in ("fov_h_deg", "fov_v_deg"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, v.in_range(name, getattr(self, name), 0.0, 180.0,
                                                          closed=False))
        object.__setattr__(self, "dof", v.integer("dof", self.dof, minimum=0))
        for name in ("size_cm", "camera_height_mm"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name)))
        object.__setattr__(self, "weight_kg", v.positive_scalar("weight_kg", self.weight_kg))
        if not isinstance(self.notes, dict) or not all(
                isinstance(k, str) and isinstance(x, str) for k, x in self.notes.items()):
            raise ValueError(f"notes must be a dict of strings, got {v.show(self.notes)}")

    @property
    def width(self) -> int:
        return self.resolution[0]

    @property
    def height(self) -> int:
        return self.resolution[1]

    def intrinsics(self, fov_h_deg: float | None = None,
                   fov_v_deg: float | None = None) -> CameraIntrinsics:
        """Camera intrinsics from the resolution and the opening angles of the table.

        Parameters
        ----------
        fov_h_deg, fov_v_deg : float, optional
            Override the table's opening angles (degrees, in (0, 180)); required for a robot
            whose table gives none (the A-series).

        Returns
        -------
        CameraIntrinsics
            Focal lengths (pixels) from the resolution and the opening angles
            (:meth:`~worldmodel.vision.camera.CameraIntrinsics.from_fov`), principal point at the
            image centre as ``from_fov`` places it.

        Raises
        ------
        ValueError
            If no opening angle is known (neither in the table nor passed), an angle is not in
            (0, 180), or the angles give no camera (a subnormal angle).
        """
        fh = self.fov_h_deg if fov_h_deg is None else fov_h_deg
        fv = self.fov_v_deg if fov_v_deg is None else fov_v_deg
        if fh is None or fv is None:
            raise ValueError(
                f"{self.name}: table {self.table} gives no opening angle; pass fov_h_deg and "
                f"fov_v_deg (got fov_h_deg={fov_h_deg!r}, fov_v_deg={fov_v_deg!r})"
            )
        fh = v.in_range("fov_h_deg", fh, 0.0, 180.0, closed=False)
        fv = v.in_range("fov_v_deg", fv, 0.0, 180.0, closed=False)
        try:
            return CameraIntrinsics.from_fov(self.width, self.height, math.radians(fh),
                                             math.radians(fv))
        except ValueError as exc:            # a subnormal angle: tan(fov/2) rounds to 0
            raise ValueError(f"fov_h_deg = {fh!r}, fov_v_deg = {fv!r} give no camera: "
                             f"{exc}") from None

    def camera(self, tilt: float = 0.0, roll: float = 0.0, pan: float = 0.0,
               height: float | None = None, **fov: float) -> Camera:
        """A :class:`~worldmodel.vision.camera.Camera` of this robot.

        ``height`` defaults to the spec's typical camera height (mm); ``fov`` may hold
        ``fov_h_deg``/``fov_v_deg`` overrides as for :meth:`intrinsics`.

        Parameters
        ----------
        tilt : float, optional
            Camera tilt, rad, in (-pi/2, pi/2) (positive looks down); 0 by default.
        roll : float, optional
            Camera roll, rad, in [-pi, pi]; 0 by default.
        pan : float, optional
            Camera pan, rad, in [-pi, pi]; 0 by default.
        height : float, optional
            Camera height above the ground, mm, > 0; the spec's ``camera_height_mm`` by default.
        **fov : float
            ``fov_h_deg`` and/or ``fov_v_deg`` (degrees, in (0, 180)), passed to :meth:`intrinsics`.

        Returns
        -------
        Camera
            The robot's camera intrinsics with the pose ``(height, tilt, roll, pan)``.

        Raises
        ------
        ValueError
            If no camera height is known and none is passed, or an argument is out of range (see
            :meth:`intrinsics` and :class:`~worldmodel.vision.camera.CameraPose`).
        """
        h = self.camera_height_mm if height is None else height
        if h is None:
            raise ValueError(f"{self.name}: no typical camera height known; pass height (mm, > 0)")
        return Camera(self.intrinsics(**fov), CameraPose(height=h, tilt=tilt, roll=roll, pan=pan))


AIBO_ERS7 = RobotSpec(
    key="aibo", name="Aibo ERS-7", maker="Sony", resolution=(208, 160), fps=30,
    fov_h_deg=55.0, fov_v_deg=44.0, system="Aperios", cpu="576 MHz", ram="64 MB SDRAM",
    dof=20, size_cm=None, weight_kg=1.6, camera_height_mm=150.0, table="B.1",
    notes={
        "camera_height_mm": "thesis §B.1: 'geringe Höhe der Kamera über dem Boden von ca. 15cm'",
        "neck": "thesis §B.1: the neck joint develops play of up to 10 degrees",
        "size_cm": "not given in table B.1",
    },
)

NAO_V3 = RobotSpec(
    key="nao", name="Nao V3+", maker="Aldebaran Robotics", resolution=(640, 480), fps=30,
    fov_h_deg=45.0, fov_v_deg=34.5, system="Embedded Linux", cpu="500 MHz x86 AMD Geode",
    ram="256 MB SDRAM", dof=21, size_cm=58.0, weight_kg=4.8, camera_height_mm=460.0,
    table="B.2",
    notes={"camera_height_mm": "assumption of this book, not in the thesis (robot size 58 cm)"},
)

A_SERIES = RobotSpec(
    key="a-series", name="A-series", maker="HU Berlin (Humanoid Team Humboldt), on Bioloid",
    resolution=(320, 240), fps=5, fov_h_deg=None, fov_v_deg=None, system="Windows CE",
    cpu="450 MHz Intel XScale", ram="64 MB", dof=21, size_cm=58.0, weight_kg=4.8,
    camera_height_mm=None, table="B.3",
    notes={
        "fov": "printed as 'x°' in table B.3: interchangeable lenses, no value given",
        "size_cm": "printed as in table B.2 (58 cm, 4.8 kg) - probably copied from the Nao's table",
        "computer": "a Fujitsu-Siemens Pocket Loox PDA",
    },
)

ROBOTS: dict[str, RobotSpec] = {r.key: r for r in (AIBO_ERS7, NAO_V3, A_SERIES)}


def get_robot(key: str) -> RobotSpec:
    """Look a robot up by key: ``'aibo'``, ``'nao'`` or ``'a-series'``.

    Parameters
    ----------
    key : str
        The robot's key, one of ``'aibo'``, ``'nao'``, ``'a-series'``.

    Returns
    -------
    RobotSpec
        The robot's entry of appendix B (:data:`AIBO_ERS7`, :data:`NAO_V3` or :data:`A_SERIES`).

    Raises
    ------
    ValueError
        If ``key`` is not a string or not one of the keys.
    """
    v.text("key", key)
    try:
        return ROBOTS[key]
    except KeyError:
        raise ValueError(f"key must be one of {sorted(ROBOTS)}, got {key!r}") from None
