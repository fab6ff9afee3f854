"""Independent reference solutions of one cable, for the tests of every part.

- :mod:`references.moorpy_ref`: MoorPy's ``catenary`` (about 1e-7 relative), its traps handled,
  results in cablesag's sign convention.
- :mod:`references.mpmath_ref`: Irvine's elastic catenary solved by ``mpmath.findroot`` at
  40 significant digits (forward and inverse).
- :mod:`references.lumped_chain`: a chain of N elastic segments with nodal weights, whose end
  forces converge to the elastic catenary as O(1/N^2).
- :mod:`references.pulley_ref`: a straight cable leaving a swivel pulley, by CASPR's steps in
  numpy and by the tangency condition solved with a generic root finder.

None of them imports :mod:`cablesag`.
"""
