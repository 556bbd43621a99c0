"""Sensing cost and plant stepping speed of the Drake world.

    python benchmarks/bench_world.py [--json]

1. One 360-beam scan (RangeSensor through SceneGraph's query object) with 25
   cylinders and 6 boxes, median over many evaluations; also the numpy ray
   casting alone and the obstacle detector.
2. The real-time factor of a 20 s open-loop run (constant wheel commands that
   drive and turn the robot) in plant mode (MultibodyPlant, 1e-2 s step) and in
   kinematic mode.
3. Many obstacles: the paper's §4.2 run (kinematic, Method II) with 1000 more
   columns — spread over a 120 m square outside the run's region, or packed
   beside the path within sensing range — the closed loop's wall time (the
   simulation alone) against the paper layout's, and the time to build each
   world.
"""

import argparse
import dataclasses
import json
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.kinematics import inverse_kinematics
from fpm_drake.fpm.planar_scene import range_scan
from fpm_drake.scenario import load_named_scenario, load_scenario
from fpm_drake.world import make_world


def clutter_yaml(seed=0) -> str:
    rng = np.random.default_rng(seed)
    cylinders, boxes = [], []
    while len(cylinders) < 25:
        x, y = rng.uniform(-6, 6, 2)
        if np.hypot(x, y) > 1.5:
            cylinders.append(f"{{x: {x:.3f}, y: {y:.3f}, radius: {rng.uniform(0.1, 0.4):.3f}}}")
    while len(boxes) < 6:
        x, y = rng.uniform(-6, 6, 2)
        if np.hypot(x, y) > 2.0:
            yaw, length, width = rng.uniform(-3, 3), rng.uniform(0.3, 1.5), rng.uniform(0.2, 0.6)
            boxes.append(f"{{x: {x:.3f}, y: {y:.3f}, yaw: {yaw:.3f}, "
                         f"length: {length:.3f}, width: {width:.3f}}}")
    return f"{{cylinders: [{', '.join(cylinders)}], boxes: [{', '.join(boxes)}]}}"


def median_us(function, repeats):
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples) * 1e6


def sensing(repeats=2000) -> dict:
    scenario = load_scenario(data=f"name: clutter\nworld: {clutter_yaml()}\n")
    world = make_world(scenario.replaced(mode="kinematic"))
    context = world.diagram.CreateDefaultContext()
    sensor = world.diagram.GetSubsystemByName("robot_range_sensor")
    detector = world.diagram.GetSubsystemByName("robot_obstacle_detector")
    sensor_context = sensor.GetMyContextFromRoot(context)
    detector_context = detector.GetMyContextFromRoot(context)
    query_object = world.diagram.GetOutputPort("query_object").Eval(context)
    scene = sensor.reader.read(query_object)  # the scene the sensor sees

    def scan_through_drake():
        context.SetTime(context.get_time() + 1e-3)  # invalidates the cached scan
        sensor.ranges_output.Eval(sensor_context)

    def scan_and_detect():
        context.SetTime(context.get_time() + 1e-3)
        detector.obstacles_output.Eval(detector_context)

    grid = direction_grid(360)
    return {
        "cylinders": len(scene.circles), "boxes": len(scene.boxes), "beams": 360,
        "range_sensor_us": median_us(scan_through_drake, repeats),
        "ray_casting_numpy_us": median_us(lambda: range_scan(scene, (0, 0, 0), grid, 4.0),
                                          repeats),
        "range_sensor_and_detector_us": median_us(scan_and_detect, repeats),
    }


def open_loop_real_time_factor(mode: str, duration=20.0) -> dict:
    scenario = load_scenario(data="""
name: open_loop
world:
  cylinders: [{x: 2.5, y: 1.2, radius: 0.3}, {x: 2.5, y: -1.2, radius: 0.3},
              {x: 2.5, y: 1.8, radius: 0.3}, {x: 2.5, y: -1.8, radius: 0.3}]
""")
    world = make_world(scenario.replaced(mode=mode))
    builder = DiagramBuilder()
    system = builder.AddSystem(world.diagram)
    wheels = world.robots[0].wheels
    command = inverse_kinematics(np.array([0.3, 0.1, 0.2]), wheels.jacobian)
    source = builder.AddSystem(ConstantVectorSource(command))
    builder.Connect(source.get_output_port(), system.GetInputPort("robot_wheel_speed_command"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    return {"mode": mode, "sim_time_s": duration, "wall_time_s": wall,
            "real_time_factor": duration / wall,
            "time_step_s": scenario.replaced(mode=mode).time_step()}


def with_columns(scenario, count: int, packed: bool, seed: int = 0):
    """``scenario`` with ``count`` more 0.1 m columns: spread over a 120 m square
    outside the run's region (x −10…20, |y| < 8), or packed in the bands
    2.5–12 m either side of the path (x −4…14), where the sensor sees them."""
    from fpm_drake.scenario import CylinderSpec

    rng = np.random.default_rng(seed)
    columns = list(scenario.world.cylinders)
    while len(columns) < len(scenario.world.cylinders) + count:
        if packed:
            x, y = rng.uniform(-4.0, 14.0), rng.uniform(-12.0, 12.0)
            if abs(y) < 2.5:
                continue
        else:
            x, y = rng.uniform(-60.0, 60.0, 2)
            if abs(y) < 8.0 and -10.0 < x < 20.0:
                continue
        columns.append(CylinderSpec(name=f"extra_{len(columns)}", x=float(x), y=float(y),
                                    radius=0.1))
    return dataclasses.replace(scenario, world=dataclasses.replace(scenario.world,
                                                                   cylinders=columns))


def many_obstacles(count: int = 1000, repeats: int = 3) -> dict:
    from fpm_drake.simulation import make_closed_loop, run_closed_loop

    paper = load_named_scenario("paper_gap_method_2").replaced(mode="kinematic")
    result = {"columns": count}
    for label, scenario in (("paper", paper), ("spread", with_columns(paper, count, False)),
                            ("packed", with_columns(paper, count, True))):
        builds, walls = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            loop = make_closed_loop(scenario, log_pmfs=False)
            builds.append(time.perf_counter() - start)
            run = run_closed_loop(loop)
            walls.append(run.summary["wall_time_s"])
        result[label] = {"build_s": min(builds), "wall_s": min(walls),
                         "sim_time_s": run.summary["sim_time_s"],
                         "outcome": run.summary["outcome"]}
    for label in ("spread", "packed"):
        result[label]["step_cost_ratio"] = (
            (result[label]["wall_s"] / result[label]["sim_time_s"])
            / (result["paper"]["wall_s"] / result["paper"]["sim_time_s"]))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    result = {"sensing": sensing(),
              "open_loop": [max((open_loop_real_time_factor(m) for _ in range(3)),
                                key=lambda r: r["real_time_factor"])
                            for m in ("plant", "kinematic")],
              "many_obstacles": many_obstacles()}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    s = result["sensing"]
    print(f"scan: {s['beams']} beams, {s['cylinders']} cylinders + {s['boxes']} boxes")
    print("| what | median [µs] |\n|---|---:|")
    print("| RangeSensor output (query object → scene → ray casting) | "
          f"{s['range_sensor_us']:.0f} |")
    print(f"| ray casting alone (numpy) | {s['ray_casting_numpy_us']:.0f} |")
    print(f"| RangeSensor + ObstacleDetector | {s['range_sensor_and_detector_us']:.0f} |")
    print("\nopen loop, 20 s simulated, best of 3")
    print("| mode | time step [s] | wall [s] | real-time factor |\n|---|---:|---:|---:|")
    for r in result["open_loop"]:
        print(f"| {r['mode']} | {r['time_step_s']} | {r['wall_time_s']:.3f} | "
              f"{r['real_time_factor']:.0f}× |")
    print("\n" + many_obstacles_markdown(result["many_obstacles"]))


def many_obstacles_markdown(m: dict) -> str:
    lines = ["| world | build [s] | simulated [s] | wall [s] | step cost vs paper | outcome |",
             "|---|---:|---:|---:|---:|---|"]
    for label, what in (("paper", "paper §4.2 layout (4 columns)"),
                        ("spread", f"+ {m['columns']} columns spread outside the run"),
                        ("packed", f"+ {m['columns']} columns packed beside the path")):
        r = m[label]
        ratio = f"{r['step_cost_ratio']:.2f}×" if "step_cost_ratio" in r else "1×"
        lines.append(f"| {what} | {r['build_s']:.2f} | {r['sim_time_s']:.2f} | "
                     f"{r['wall_s']:.3f} | {ratio} | {r['outcome']} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
