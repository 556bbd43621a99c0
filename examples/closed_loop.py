"""Build the closed loop in Python, run Drake's Simulator yourself, read the logs.

    python examples/closed_loop.py

The same run as `fpm-drake simulate` (paper §4.2, Method II), step by step.
"""

import numpy as np
from pydrake.systems.analysis import Simulator

from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import RunMonitor, make_closed_loop

scenario = load_named_scenario("paper_gap_method_2")
loop = make_closed_loop(scenario)  # world + sensors + FPM controllers + IK + loggers

simulator = Simulator(loop.diagram)
simulator.set_monitor(RunMonitor(loop))  # stops at the goal, on contact, or when stuck
simulator.AdvanceTo(scenario.simulation.duration)

context = simulator.get_context()
state = loop.diagram.GetOutputPort("robot_state").Eval(context)
print(f"stopped at t = {context.get_time():.2f} s, pose ({state[0]:.3f}, {state[1]:.3f}, "
      f"{state[2]:+.3f} rad)")

log = loop.loggers["robot_state"].FindLog(context)
theta = log.data()[2]
print(f"largest |heading| on the way: {np.max(np.abs(theta)):.2f} rad")

# Any control step's PMFs (the paper's Figs. 7, 9 and 12): the controller's
# held PMFs, one logged vector per step; pmf_layout says where each lies.
pmfs = loop.loggers["held_pmfs"].FindLog(context)
mu_mix = pmfs.data()[loop.controller.pmf_layout["translational_mu_mix"]]
step = 100
print(f"at t = {pmfs.sample_times()[step]:.2f} s the translational mu_mix peaks at "
      f"{np.max(mu_mix[:, step]):.3f}")
