"""Test-only prototypes of what the compiled core will do, built on cablesag's public API and
scipy, checked numerically in the tests beside them and against independent references
(MoorPy): they fix the equations before they are compiled.

- :mod:`prototypes.pulley_sag`: a sagging elastic catenary over a swivel pulley
  (``docs/pulleys.md``): the exit point where the catenary's tangent is the circle's, the
  length from the anchor, the forward problem and the cable's stiffness with the pulley terms.
"""
