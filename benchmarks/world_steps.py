"""World steps per second without rendering: one world, and batches of 1, 100 and 10,000.

Targets (issue 2): one control period of a single world (all physics
sub-steps, pedestrian and sensors) under 200 us; at 10,000 batched worlds at
least one million world-steps per second.

Run: ``python -m benchmarks.world_steps [--repeats 7]``
"""

from __future__ import annotations

import argparse

import numpy as np

from benchmarks.results import median_seconds, write_section
from eval.episode.scenarios import get_scenario
from vehicle_model.actuators import Command
from vehicle_model.batch import BatchWorld
from vehicle_model.params import VehicleParams
from vehicle_model.world import WorldConfig

SCENARIO = get_scenario("random-walk")


def single_world_us(model: str, steps: int, repeats: int) -> float:
    world = SCENARIO.make_world(WorldConfig(vehicle=VehicleParams(model=model)))
    commands = [Command(40.0 * np.sin(0.03 * k), 35.0) for k in range(steps)]

    def episode() -> None:
        world.reset(0)
        for cmd in commands:
            world.step(cmd)

    return median_seconds(episode, repeats) / steps * 1e6


def batched_steps_per_s(n: int, model: str, steps: int, repeats: int) -> float:
    config = SCENARIO.world_config(WorldConfig(vehicle=VehicleParams(model=model)))
    rng = np.random.default_rng(0)
    batch = BatchWorld(config, [SCENARIO.walk(rng, 1.0, "A") for _ in range(n)])
    steering = np.linspace(-40.0, 40.0, n)
    throttle = np.full(n, 35.0)

    def episode() -> None:
        batch.reset(0)
        for _ in range(steps):
            batch.step(steering, throttle)

    return n * steps / median_seconds(episode, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    rows = []
    for model in ("kinematic", "single_track"):
        us = single_world_us(model, 600, args.repeats)
        rows.append(f"| single world, {model} | {us:,.1f} us per control period | {1e6 / us:,.0f} |")
        for n, steps in ((1, 300), (100, 150), (10_000, 30)):
            rate = batched_steps_per_s(n, model, steps, args.repeats)
            rows.append(f"| batch of {n:,}, {model} | {1e6 * n / rate:,.1f} us per batch step | {rate:,.0f} |")
    body = ("Control rate 15 Hz, RK4 sub-steps of at most 20 ms (4 per period), pedestrian and "
            "sensors included, no rendering; medians of "
            f"{args.repeats} runs.\n\n| case | time | world-steps per second |\n|---|---:|---:|\n"
            + "\n".join(rows))
    print(body)
    write_section("World steps", f"python -m benchmarks.world_steps --repeats {args.repeats}", body)


if __name__ == "__main__":
    main()
