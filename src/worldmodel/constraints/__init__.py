r"""Constraints, constraint nets, their quality measures and their propagation (thesis ch. 3).

Variables ``v_1, ..., v_k`` with real domains span the universe
``U = Dom(v_1) x ... x Dom(v_k)`` (3.1), ``Dom(v) ⊆ R`` (3.2), so ``U ⊆ R^k``. A *constraint* is
a subset ``C ⊆ U`` and ``beta`` is a solution of ``C`` iff ``beta ∈ C`` (Def. 3.1.1); a *constraint
net* is a finite set of constraints, solved by the points of ``⋂ C`` and inconsistent if that
is empty (Def. 3.1.2).

What is here
------------
* :class:`Constraint` -- the abstract set ``C ⊆ R^k``: :meth:`~Constraint.contains`,
  the Euclidean distance ``d(p, C)`` (3.5)/(3.8) and the minimal conservative interval
  propagation ``d_minc(D, C)`` (Def. 3.4.1) on a :class:`~worldmodel.constraints.intervals.BoxUnion`.
  Concrete sets with *exact* distance and *exact* ``d_minc``: :class:`UnionConstraint`
  (a union of boxes, (3.26)) and :class:`BoxConstraint`, :class:`DiscConstraint`,
  :class:`RingConstraint`, :class:`HalfPlaneConstraint`, :class:`HyperplaneConstraint`,
  :class:`SegmentConstraint`, :class:`PointConstraint`; the generic, *numerical*
  :class:`SetConstraint` (a predicate sampled on a grid).
* :func:`set_distance` (3.5) and :func:`hausdorff` (3.6) between sets.
* :class:`ConstraintNet` with ``d^(p, C) = sum_i d(p, C_i)`` (3.9) and ``P_C(s)`` (3.10);
  :func:`inconsistency` ``IK`` (3.11)/(3.12), :func:`ambiguity` ``Amb`` (3.14),
  :func:`solution_sample` (samples of ``P_C(s)``).
* Propagation: :func:`bscp` (Algorithm 1, Def. 3.3.1) with pluggable selection, propagation and
  stop functions; :func:`mci` (Algorithm 2) on boxes and unions of boxes (§3.4.1);
  the numerical checks :func:`is_locally_consistent` (Def. 3.3.2) and :func:`is_conservative`
  (Def. 3.3.3); the non-convergence example (3.21)-(3.24), :func:`example_nonconvergent`.

Conventions of the sets
-----------------------
* Points are ``(m, k)`` arrays; a single ``(k,)`` point gives a scalar (0-d) result. For
  ``k = 1`` pass ``(m, 1)``.
* All sets are closed. Thin sets (segments, hyperplanes, points) contain a floating-point point
  only if it lies on them exactly; pass ``tol > 0`` to :meth:`Constraint.contains` to accept
  points within distance ``tol``.
* ``propagate_box`` works box by box on a union ``D`` (distributivity (3.29)); boxes whose
  intersection with ``C`` is empty are dropped, so the empty union means ``D ∩ C = ∅``.
  Results of rings, discs, segments and half-spaces are rounded *outwards* by a few ulps of the
  problem scale and clipped to ``D``, so that floating-point rounding can never make the
  propagation non-conservative. Boxes, unions, points and hyperplanes are computed without
  rounding steps beyond ``max``/``min`` and one division (exact for dyadic data such as
  (3.21)-(3.24)).
* The hot paths (distance, membership, box propagation) are numpy-only, vectorised over the
  points and over the boxes of a union.

Thesis notes (verified)
-----------------------
* BSCP (§3.3) is stated "über den Variablen v1, ..., v1 mit dem Wertebereich
  U = Dom(v1) x ... x Dom(v1)" -- a misprint for ``v_1, ..., v_k``; likewise line 7 of
  Algorithm 2 writes ``D(v_1) x ... x D(v_n)`` although its input has ``V = {v_1, ..., v_k}``
  (``n`` is the number of constraints). Everything here is for ``k`` variables.
* (3.10) writes ``P_C(s) = {p | d(p, C) <= s}``; the distance meant is ``d^`` of (3.9)
  (Def. 3.2.1), which is what :meth:`ConstraintNet.in_P` uses.
* The example (3.21)-(3.24) says the propagation function is the set intersection, but
  ``C_2 ∩ D_0`` is a segment, not the printed box ``[0, 1] x [0, 0.5]``: the printed sequence is
  that of the *interval* propagation ``d_minc`` (the projection intervals of ``D ∩ C``). With the
  exact intersection the sequence is stationary after two steps at ``{(0, 0)}``, as Corollary
  3.3.1 says it must be.

Modules
-------
The package follows the thesis' sections: :mod:`~worldmodel.constraints.sets` (§3.1, the sets
and nets), :mod:`~worldmodel.constraints.measures` (§3.2, distances, IK, Amb),
:mod:`~worldmodel.constraints.propagation` (§3.3-§3.4, BSCP, MCI, the checks) and
:mod:`~worldmodel.constraints.intervals` (§3.4, boxes and unions of boxes, soft-cut, the
interval hull: the sets chapter 4 computes with). The sets, measures and propagation are
importable from ``worldmodel.constraints`` itself; the intervals from their module.
"""

from __future__ import annotations

from worldmodel.constraints.measures import (
    IKResult, ambiguity, hausdorff, inconsistency, is_consistent, set_distance, solution_sample,
)
from worldmodel.constraints.propagation import (
    MCIResult, bscp, example_nonconvergent, is_conservative, is_locally_consistent, mci,
    propagate_intersection, propagate_minc, propagate_soft, select_random,
    select_round_robin, simplify, stop_after, stop_when_stationary, stop_when_unchanged,
)
from worldmodel.constraints.sets import (
    BoxConstraint, Constraint, ConstraintNet, DiscConstraint, HalfPlaneConstraint,
    HyperplaneConstraint, PointConstraint, RingConstraint, SegmentConstraint,
    SetConstraint, UnionConstraint,
)

__all__ = [
    "Constraint",
    "UnionConstraint",
    "BoxConstraint",
    "RingConstraint",
    "DiscConstraint",
    "HalfPlaneConstraint",
    "HyperplaneConstraint",
    "SegmentConstraint",
    "PointConstraint",
    "SetConstraint",
    "ConstraintNet",
    "set_distance",
    "hausdorff",
    "inconsistency",
    "is_consistent",
    "IKResult",
    "ambiguity",
    "solution_sample",
    "bscp",
    "select_round_robin",
    "select_random",
    "propagate_intersection",
    "propagate_minc",
    "propagate_soft",
    "stop_after",
    "stop_when_unchanged",
    "stop_when_stationary",
    "mci",
    "MCIResult",
    "simplify",
    "is_locally_consistent",
    "is_conservative",
    "example_nonconvergent",
]
