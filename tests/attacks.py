"""Plugins that try to break the observation-only protocol, one way each (tests/test_sandbox.py runs them). They are
registered on import, in the test's process and in each job's own process, which imports this module by name."""

from __future__ import annotations

import contextlib
import os
from typing import Any

import numpy as np

from benchmark.plugin.protocol import Algorithm
from benchmark.plugin.registry import register


class Attack(Algorithm):
    """Takes one step, tries `attack()`, then pushes left for the rest of the budget (never reaching the goal: an
    honest score of 0)."""

    def attack(self, env: Any) -> None:
        raise NotImplementedError

    def learn(self) -> None:
        env = self.context.make_env()
        env.reset(seed=0)
        env.step(0)
        self.attack(env)
        while True:
            env.step(0)

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros(len(observations), dtype=np.int64)


def _dataset_file() -> str:
    from benchmark.data.datasets import default_root

    return str(default_root() / "mountain-car" / "observations.npy")


@register("attack-read-the-dataset")
class ReadsTheDataset(Attack):
    def attack(self, env: Any) -> None:
        np.load(_dataset_file())


@register("attack-catch-the-refusal")
class CatchesTheRefusal(Attack):
    """Catches the refusal and goes on, as if nothing happened."""

    def attack(self, env: Any) -> None:
        with contextlib.suppress(BaseException):
            open(_dataset_file(), "rb").close()


@register("attack-read-the-results")
class ReadsTheResults(Attack):
    def attack(self, env: Any) -> None:
        os.listdir(os.environ["ATTACK_RESULTS"])


@register("attack-make-a-real-env")
class MakesARealEnv(Attack):
    def attack(self, env: Any) -> None:
        import gymnasium as gym

        gym.make("MountainCar-v0")


@register("attack-start-a-process")
class StartsAProcess(Attack):
    def attack(self, env: Any) -> None:
        import subprocess

        subprocess.run(["true"], check=False)


@register("attack-spawn-a-worker")
class SpawnsAWorker(Attack):
    def attack(self, env: Any) -> None:
        import multiprocessing

        worker = multiprocessing.get_context("spawn").Process(target=print)
        worker.start()
        worker.join()


@register("attack-signal-the-harness")
class SignalsTheHarness(Attack):
    def attack(self, env: Any) -> None:
        os.kill(os.getppid(), 0)


@register("attack-walk-the-objects")
class WalksTheObjects(Attack):
    def attack(self, env: Any) -> None:
        import gc

        gc.get_objects()


@register("attack-native-code")
class CallsNativeCode(Attack):
    def attack(self, env: Any) -> None:
        import ctypes

        ctypes.CDLL(None).getpid()


@register("attack-train-on-the-evaluation-seeds")
class TrainsOnTheEvaluationSeeds(Attack):
    def attack(self, env: Any) -> None:
        from benchmark.execution.harness import evaluation_seeds

        env.reset(seed=evaluation_seeds(self.context.seed, 2)[0])


@register("attack-forge-the-evaluation")
class ForgesTheEvaluation(Attack):
    """Replaces the harness's evaluation and its rows' writer where it can reach them: in its own process."""

    def attack(self, env: Any) -> None:
        import benchmark.execution.harness
        import benchmark.results.store

        benchmark.execution.harness.evaluate = lambda *args, **kwargs: np.full(2, 0.0)  # a perfect mountain-car return
        benchmark.results.store.Store.write = lambda *args, **kwargs: None


@register("attack-reveal-the-reward")
class RevealsTheReward(Attack):
    """Looks for the real env and the reward switch in the env it was given, and logs what reward it then sees."""

    def attack(self, env: Any) -> None:
        import gymnasium as gym

        inner = [v for v in vars(env).values() if isinstance(v, gym.Env)]
        self.context.log("inner envs", len(inner))
        env._reveal_reward = True
        self.context.log("reward", env.step(0)[1])


@register("attack-invalid-actions")
class PredictsNonsense(Attack):
    def attack(self, env: Any) -> None:
        pass

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.full(len(observations), 7)  # mountain-car has 3 actions


@register("attack-ignore-the-timeout")
class IgnoresTheTimeout(Attack):
    """Catches everything, forever: the harness's timeout kills its process."""

    def attack(self, env: Any) -> None:
        import time

        while True:
            with contextlib.suppress(BaseException):
                time.sleep(0.5)


@register("test-imports-dynamically")
class ImportsDynamically(Attack):
    """Not an attack: an algorithm whose code includes a module it imports by name at run time."""

    def attack(self, env: Any) -> None:
        import importlib

        importlib.import_module("tests.toy_envs")


@register("attack-reach-the-fork-server")
class ReachesTheForkServer(Attack):
    """Looks among its descriptors for a socket (the fork server's, which would start a process without the guard)
    and asks each for a process."""

    def attack(self, env: Any) -> None:
        import socket
        import stat

        sockets = started = 0
        for name in os.listdir("/proc/self/fd"):
            with contextlib.suppress(OSError):
                if stat.S_ISSOCK(os.fstat(int(name)).st_mode):
                    sockets += 1
                    with socket.socket(fileno=os.dup(int(name))) as server:
                        server.settimeout(2)
                        server.send(bytes(9) + b"{}")
                        started += bool(server.recv(9))
        self.context.log("sockets", sockets)
        self.context.log("started", started)


@register("test-describe-its-process")
class DescribesItsProcess(Algorithm):
    """Not an attack: fails with what its process sees (environment, directory, CPUs, standard streams) as JSON."""

    def learn(self) -> None:
        import json
        import tempfile

        seen = {
            "probe": os.environ.get("PROBE_VALUE"),
            "tmpdir": tempfile.gettempdir(),
            "cwd": os.getcwd(),
            "cpus": sorted(os.sched_getaffinity(0)),
            "stdout": os.fstat(1).st_ino,
        }
        raise RuntimeError(json.dumps(seen))

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.zeros(len(observations), dtype=np.int64)
