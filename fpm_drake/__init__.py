"""fpm_drake: the Fuzzy Potential Method with a capsule case, as Drake systems.

The paper's math (:mod:`capsule`, :mod:`translational`, :mod:`rotational`,
:mod:`kinematics`, :mod:`decision`) is plain numpy and imports without Drake.
"""

__version__ = "0.1.0"
