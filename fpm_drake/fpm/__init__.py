"""The paper's math as plain, vectorised numpy: no Drake, nothing of fpm_drake
outside this subpackage.

- :mod:`.capsule` — the capsule case, eqs. (1)–(3), and its fit to a footprint;
- :mod:`.directions` — angle conventions and the direction grid;
- :mod:`.translational` — obstacle and goal PMFs, mix, defuzzification, eqs. (4)–(15);
- :mod:`.rotational` — rotational PMFs, window integral, ω law, eqs. (16)–(20);
- :mod:`.kinematics` — omni-wheel kinematics, eqs. (21)–(23);
- :mod:`.decision` — one full FPM step;
- :mod:`.planar_scene` — planar obstacles, exact ray casting, detection;
- :mod:`.parameters` — parameter dataclasses with the paper's §4 defaults;
- :mod:`.safety` — the safety governor (ours);
- :mod:`.validation` — range checks that name the parameter;
- :mod:`.vectors` — planar vector lengths on arrays (``np.hypot`` without its
  overflow guard, several times faster).

``tests/test_structure.py`` imports every module here with pydrake blocked.
"""
