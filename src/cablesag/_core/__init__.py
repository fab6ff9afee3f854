"""The compiled core: every hot kernel of cablesag, compiled once with numba.

Internal: the public modules (``cablesag.cables``, ``geometry``, ``statics``, ``kinematics``,
``workspace``) check their inputs once, build plain arrays, call these kernels and wrap what
they return in their result types. The interface of each module is listed in
``docs/core.md``, with array shapes and units.

Conventions of every kernel:

- arguments and results are floats, ints, bools and contiguous float64/int64/bool arrays:
  no Python objects, no dataclasses, no checks (the callers validated everything);
- a kernel never raises on numbers: a failure is a status code in its result;
- the scalar kernel is the formula; a batch kernel is a loop over it (``numba.prange`` where
  sharing the work between the cores pays), so that each formula exists once;
- compiled on first use and cached on disk (``_jit``).
"""
