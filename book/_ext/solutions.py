"""Sphinx extension: ``hide_solutions`` also hides *gated* solutions.

The exercises' solutions contain code cells, so they use sphinx-exercise's gated form::

    ```{solution-start} ex-label
    :class: dropdown
    ```
    text and code cells
    ```{solution-end}
    ```

With ``hide_solutions: true`` (the instructor's build without solutions, ``make book
SOLUTIONS=0``) sphinx-exercise 1.2.1 drops the ``solution-start`` directive but leaves
everything up to ``solution-end`` on the page: the worked solution would still be printed,
only without its title. Here ``solution-start`` leaves a marker instead, and a transform
removes the marker, the content after it and the ``solution-end`` node. (The code cells
still run in the build, so the answers are still checked.) Without ``hide_solutions``
nothing changes.
"""

from __future__ import annotations

from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.transforms import SphinxTransform
from sphinx.util import logging
from sphinx_exercise.directive import SolutionStartDirective
from sphinx_exercise.nodes import solution_end_node

logger = logging.getLogger(__name__)


class hidden_solution(nodes.Element):
    """Where a hidden gated solution starts (removed before writing)."""


class HiddenSolutionStart(SolutionStartDirective):
    def run(self) -> list[nodes.Node]:
        result = super().run()
        if self.env.app.config.hide_solutions:
            return [hidden_solution(label=self.arguments[0])]
        return result


class RemoveHiddenSolutions(SphinxTransform):
    """Remove each hidden solution: its marker, what follows it and its ``solution-end``."""

    # before sphinx-exercise's gated transforms (priority 10)
    default_priority = 5

    def apply(self, **kwargs: Any) -> None:
        for marker in list(self.document.findall(hidden_solution)):
            parent = marker.parent
            start = parent.index(marker)
            end = next((i for i in range(start + 1, len(parent.children))
                        if isinstance(parent.children[i], solution_end_node)), None)
            if end is None:
                logger.warning("hidden solution %s: no solution-end after it in the same "
                               "block", marker["label"], location=marker)
                parent.remove(marker)
                continue
            for child in parent.children[start:end + 1]:
                parent.remove(child)


def setup(app: Sphinx) -> dict[str, Any]:
    app.setup_extension("sphinx_exercise")
    app.add_node(hidden_solution)
    app.add_directive("solution-start", HiddenSolutionStart, override=True)
    app.add_transform(RemoveHiddenSolutions)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
