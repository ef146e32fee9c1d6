"""Two-parameter continuation of codimension-one bifurcation curves.

A curve of PD, SN (fold), NS or grazing points of period-n orbits is a curve
of zeros of F(z) = [P^n(x) - x; g(z)] in z = (x, lam1, lam2): n orbit
equations (n the model's state dimension, 6 for gear6, 2 for sdof) and one
scalar condition g, n + 1 equations in n + 2 unknowns, followed by
pseudo-arclength continuation (predict along the null vector of DF, correct
by Newton on [F; t . (z - z_pred)] = 0 with the solver of `geardyn.numerics.newton`).
The parameters are always the last two entries of z.

============== ==========================================================
``conditions`` the defining conditions: bordered determinants, second compound, grazing
``problem``    the extended system, its Newton corrector and tangent
``march``      marching along a curve; codimension-two points; edges
``seeding``    seeds from one-parameter diagrams, curves of a plane (`find_curves`)
``plan``       the diagrams and curves of a plane on several workers, kept in the serial order
============== ==========================================================

The conditions (all zero exactly on the curve):

- PD / SN: the bordered determinant of A = M + I / M - I. With borders
  b, c (the critical left / right vectors of the previous point),
  [[A, b], [c^T, 0]] [v; g] = [0; 1] gives g, which vanishes exactly when A
  is singular and stays well scaled whatever the other multipliers do
  (det(M +- I) would be the product of all n distances). Its gradient is
  dg = -w^T dA v with the left vector w; dA v is a second derivative of
  P^n, taken as a central difference of the exact first derivatives along
  v: D2P[v, e_k] = (M(x + eps v) - M(x - eps v)) e_k / (2 eps), and
  d(M v)/dlam = (S(x + eps v) - S(x - eps v)) / (2 eps) with the exact
  parameter column S = dP^n/dlam (symmetry of second derivatives). Two
  shifted flows, each with the monodromy and both parameter columns, no
  (n + 2)-fold differencing.
- NS: the same bordered determinant for C2(M) - I, the n (n - 1) / 2 square
  second compound (bialternate) matrix, whose eigenvalues are the products
  mu_i mu_j: it is singular when a pair has product 1, on a complex pair
  that is a point of the unit circle. Its gradient is dg = <dM, C> with
  C = W M V, W and V the vectors w and v as antisymmetric matrices (2-forms;
  the derivative of the second compound, written out). On the curve v is the
  wedge of the critical pair's eigenvector, so C has rank 2, and
  <D2P[., e_k], C> = sum_r sigma_r u_r^T D2P[s_r, e_k] over its singular
  triples: two central differences of the exact first derivatives along
  s_1 and s_2, four flows (forward differences of g along the n + 2
  coordinates where more than three singular values count). A
  2-state model has none: C2(M) = det M = exp(trace n T) is the same for
  every orbit (Liouville), below 1 with damping, so the NS problem is refused.
- grazing: an extremum of a switching component (from the model's surfaces
  table, `geardyn.analyses.bifurcations.grazing_table`: x5, x1, x3 for gear6, x for
  sdof) over the orbit, which the kernel locates exactly where its rate
  vanishes, minus or plus the clearance. Its gradient is exact and comes with
  it from the one flow of the orbit: at the extremum's time the rate
  vanishes, so the extremum moves as the coordinate does at that fixed time,
  i.e. by its row of the variational columns there (`flow`'s
  ``stat_gradient``), plus the clearance's own term. Forward differences
  along the n + 2 coordinates where a parameter has no exact column.

Along a curve the codimension-two points are detected as sign changes of
monitor functions between accepted points and located by Brent's method on
the arclength (every trial point corrected back onto the curve):

- "PD-grazing", "SN-grazing", "NS-grazing": a grazing test of the orbit
  changes sign on a PD / SN / NS curve, or the PD / SN / NS test on a
  grazing curve. The curve goes on through them (the condition stays
  meaningful; only the region sequence of the orbit changes there). Where
  the SN test of a period-2m orbit vanishes on a grazing curve because the
  orbit is the period-m one twice (it is born there from that orbit's PD,
  whose -1 is its +1 squared: Newton for period m from the point finds an
  orbit with a multiplier within 1e-4 of -1), the point is the period-m
  orbit's PD-grazing and is recorded as that.
- "R1", "R2": 1:1 and 1:2 resonance on an NS curve (the critical pair
  meets the real axis at +1 or -1): the curve stops.
- "cusp": a fold curve's direction in the parameter plane reverses; the
  curve stops there. Other curves stop where they turn back too ("folds
  back"); that is where their orbit family folds, an SN-grazing point on a
  grazing curve, and it is not recorded twice.

Curves also stop at the edge of the parameter box (located on the edge),
when they close, or when the step falls below ``ds_min``.
"""

from geardyn.analyses.curves.conditions import (grazing_surface, second_compound, bordered,
                                                critical_borders, critical_pair_discriminant)
from geardyn.analyses.curves.problem import (KINDS, CurveOptions, CurveEval, CurveProblem, correct, tangent)
from geardyn.analyses.curves.march import (CurvePoint, Codim2, Curve, continue_curve, line_crossings)
from geardyn.analyses.curves.seeding import (MERGE_TOL, DEFAULT_PARAMS, Seed, seeds_from_diagram, find_curves)

__all__ = ["Codim2", "Curve", "CurveEval", "CurveOptions", "CurvePoint", "CurveProblem", "DEFAULT_PARAMS", "KINDS",
           "MERGE_TOL", "Seed", "bordered", "continue_curve", "correct", "critical_borders",
           "critical_pair_discriminant", "find_curves", "grazing_surface", "line_crossings", "second_compound",
           "seeds_from_diagram", "tangent"]
