#!/usr/bin/python3
"""Runs one episode of BlockPush-v0 with random actions on a liftgym server, printing each step.

    build/server/liftgym serve &                      # listens on tcp://127.0.0.1:5555
    PYTHONPATH=build/python /usr/bin/python3 clients/python/examples/random_agent.py
"""

import argparse

import numpy as np

import liftgym


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--endpoint", default=liftgym.DEFAULT_ENDPOINT, help="server endpoint")
    parser.add_argument("--env-id", default="BlockPush-v0")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds to wait per call")
    args = parser.parse_args()

    np.set_printoptions(precision=3, suppress=True)
    with liftgym.make(args.env_id, args.endpoint, seed=args.seed, timeout=args.timeout) as env:
        env.action_space.seed(args.seed)  # reproducible actions as well as physics
        print(f"{env.env_id}: {env.liftgym_spec.description}")
        print(f"  observation {env.observation_space}\n  action      {env.action_space}")
        observation, info = env.reset()
        print(f"reset: observation {observation}, distance {info['distance']:.3f} m")
        total_reward, step = 0.0, 0
        while True:
            action = env.action_space.sample()
            observation, reward, terminated, truncated, info = env.step(action)
            step += 1
            total_reward += reward
            print(f"step {step:3d}: action {action} -> observation {observation} reward {reward:+.3f}")
            if terminated or truncated:
                break
        outcome = "success" if info.get("is_success") else ("terminated" if terminated else "truncated")
        print(f"episode over after {step} steps ({outcome}), return {total_reward:.3f}")


if __name__ == "__main__":
    main()
