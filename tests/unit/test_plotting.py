"""Plotting helpers that the book's static pages rely on.

The kernel-free players of figures fig-2-6, fig-2-9 and fig-2-12 embed their frames and must
not load anything from another host (the site test checks the built pages; this checks the
helper itself).
"""

import re

import matplotlib

matplotlib.use("Agg")

from worldmodel import plotting  # noqa: E402


def test_frames_to_jshtml_is_self_contained_fig_2_6_fig_2_9_fig_2_12():
    """fig-2-6, fig-2-9, fig-2-12: one embedded frame per value, no remote URL, no icon font."""
    values = [1.0, 2.0, 3.0]
    html = plotting.frames_to_jshtml(lambda fig, v: fig.add_subplot().plot([0, v]), values)
    assert "://" not in html
    assert "font-awesome" not in html and 'class="fa ' not in html
    assert len(re.findall(r"data:image/png;base64", html)) == len(values)
