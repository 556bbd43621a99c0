"""fpm_drake: the Fuzzy Potential Method with a capsule case, as Drake systems.

The paper's math lives in :mod:`fpm_drake.fpm` (plain numpy, importable
without Drake); the Drake systems, the world, the scenarios, the command line
and the tools sit beside it in this package.
"""

__version__ = "0.1.0"
