"""OpenCV, imported on first use: the one home of the renderer's and the detectors' import.

``import worldmodel`` and ``import worldmodel.vision`` do not load OpenCV; the renderer
(:mod:`worldmodel.vision.render`) and the detectors (:mod:`worldmodel.vision.detection`) call
:func:`cv2_module` when they first draw or detect.
"""
from __future__ import annotations

from types import ModuleType

__all__ = ["cv2_module"]


def cv2_module() -> ModuleType:
    """The ``cv2`` module (OpenCV), imported on the first call.

    Returns
    -------
    module
        ``cv2``.

    Raises
    ------
    ImportError
        If OpenCV is not installed, with the package to install (``opencv-python-headless``,
        a runtime dependency of worldmodel).
    """
    try:
        import cv2
    except ImportError as exc:           # pragma: no cover - a runtime dependency
        raise ImportError("worldmodel.vision needs OpenCV for rendering and detection: pip "
                          "install opencv-python-headless") from exc
    return cv2
