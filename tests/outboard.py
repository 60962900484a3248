"""pyyeti's outboard model (superelement 101 of its nas2cam_csuper run): where it is,
the ``[[modal_appendage]]`` key that reads it and a craft carrying it, for the tests."""

import os

try:
    import pyyeti
except ImportError:  # the tests that need it skip
    pyyeti = None

DATA = os.path.join(os.path.dirname(pyyeti.__file__), "tests", "nas2cam_csuper") if pyyeti else ""
RUN = os.path.join(DATA, "nas2cam.op2")
CENTER = [600.0, 150.0, 150.0]  # the mean of the boundary grids 3, 11, 19, 27 (mm, FE basic)
KEY = f'craig_bampton = {{ file = "{RUN}", superelement = 101, reference = {CENTER}, units = "mm-kg-s" }}'
CRAFT = f"""
[spacecraft]
name = "hub with outboard"
[hub]
mass = 12.0
inertia = [[1.5, 0, 0], [0, 2, 0], [0, 0, 1.2]]
[[modal_appendage]]
name = "outboard"
attach = [0.4, 0, 0]
{KEY}
"""
