"""The algorithm in its own process: one fresh child per job, which sees only what its task gives.

The harness (parent) owns the envs, the step counter, the evaluations, the rows and the store. The child imports the
algorithm, builds it from its task's observation-only view (demonstrations, spaces, params, seed) and trains it
through proxies of the harness's training envs; the harness asks it for actions with observations only. Its audit
hook (benchmark.execution.guard) is installed before any plugin code is imported.

    parent                                  child (forked by benchmark.execution.forkserver: child_main)
    SETUP ---------------------------------> seed, guard, import the plugin, build it
          <--------------------------------- MAKE_ENV / RESET / STEP / CLOSE / EXPERT   (requests, answered)
          <--------------------------------- LOG / VIOLATION                          (one-way)
    PREDICT / STATE / INSPECT -------------> (asked while a STEP is served: at a checkpoint)
          <--------------------------------- CODE, LEARNED, then answers until FINISH (or ERROR at any point)

Messages are framed bytes on two pipes. The hot path (a step, its observation, a batch of actions) is raw array
bytes, not pickle: pickling a small array costs more than the pipe itself (about 12 against 8 microseconds here).
The parent never unpickles what the child sends but plain data (numbers, strings, containers, numpy arrays), and
loads states with torch's weights_only, so nothing the child sends runs code in the harness.
"""

from __future__ import annotations

import contextlib
import fcntl
import importlib.util
import io
import json
import os
import pickle
import random
import struct
import subprocess
import sys
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch

from benchmark.execution import forkserver
from benchmark.execution.guard import ProtocolViolation

# Opcodes. Child -> parent:
MAKE_ENV, RESET, STEP, CLOSE, EXPERT, LOG, VIOLATION, ERROR, LEARNED, ANSWER, CODE = range(1, 12)
# Parent -> child:
SETUP, REPLY, STEP_REPLY, STEP_PICKLED, BUDGET, PREDICT, STATE, INSPECT, FINISH = range(20, 29)
HEADER = struct.Struct("<BI")  # opcode, payload length
ARRAY = struct.Struct("<8sB")  # dtype string, number of dimensions (then the shape as int64s, then the bytes)
STEP_HEAD = struct.Struct("<Bd")  # terminated | truncated << 1, reward
ENV_INDEX = struct.Struct("<H")
LOG_VALUE = struct.Struct("<d")
READ_SIZE = 1 << 16  # one read's buffer: a larger one is an mmap and a page fault per message
# Machine-wide, whatever TMPDIR says (each job has its own): the claims of one_cpu().
CPU_CLAIMS = Path("/dev/shm" if os.path.isdir("/dev/shm") else "/tmp") / f"cbirl-bench-cpus-{os.getuid()}"


class ChildFailed(Exception):
    """The algorithm raised in its process: `line` is its one-line error, `child_traceback` its traceback."""

    def __init__(self, line: str, child_traceback: str) -> None:
        super().__init__(line)
        self.line, self.child_traceback = line, child_traceback


# ------------------------------------------------------------------------------------------------ one CPU a job


@contextlib.contextmanager
def one_cpu() -> Iterator[None]:
    """Run this process, and the child it starts meanwhile (affinity is inherited), on one CPU of its own.

    The job's two processes take turns (the child waits while the harness steps its env, the harness while the child
    learns), so they lose nothing by sharing a CPU; on two, every turn wakes an idle CPU, which costs 35-50 us here
    against about 5 us for a switch on one (tests/benchmarks/sandbox_overhead.py). Each job claims its CPU with a lock
    file, so that the jobs of one machine (the pool's workers, concurrent runs) take different ones; the kernel drops
    the lock of a process that dies. With every CPU claimed, the kernel shares them as before."""
    allowed = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_setaffinity") else []
    claim = None
    with contextlib.suppress(OSError):
        CPU_CLAIMS.mkdir(exist_ok=True)
    for cpu in allowed if len(allowed) > 1 else []:
        try:
            fd = os.open(CPU_CLAIMS / str(cpu), os.O_CREAT | os.O_RDWR, 0o600)
        except OSError:
            break  # no claims possible here (a read-only temp dir): leave the scheduling to the kernel
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        claim = fd
        os.sched_setaffinity(0, {cpu})
        break
    try:
        yield
    finally:
        if claim is not None:
            os.sched_setaffinity(0, allowed)
            os.close(claim)


# ------------------------------------------------------------------------------------------------ framing


class Channel:
    """Framed messages over a pair of pipe descriptors (one per direction)."""

    def __init__(self, read_fd: int, write_fd: int) -> None:
        self.read_fd, self.write_fd = read_fd, write_fd
        self.buffer = bytearray()

    def send(self, op: int, payload: bytes = b"") -> None:
        data = memoryview(HEADER.pack(op, len(payload)) + payload)
        while data:  # a large message (a state) goes in several writes
            data = data[os.write(self.write_fd, data) :]

    def send_object(self, op: int, value: Any) -> None:
        self.send(op, pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))

    def recv(self) -> tuple[int, bytes]:
        if not self.buffer:  # the hot path: one read, one whole message
            chunk = os.read(self.read_fd, READ_SIZE)
            if len(chunk) >= HEADER.size:
                op, size = HEADER.unpack_from(chunk)
                if len(chunk) == HEADER.size + size:
                    return op, chunk[HEADER.size :]
            self.buffer += chunk
            if not chunk:
                raise EOFError("the other end of the channel closed")
        while len(self.buffer) < HEADER.size or len(self.buffer) < HEADER.size + HEADER.unpack_from(self.buffer)[1]:
            chunk = os.read(self.read_fd, READ_SIZE)
            if not chunk:
                raise EOFError("the other end of the channel closed")
            self.buffer += chunk
        op, size = HEADER.unpack_from(self.buffer)
        payload = bytes(self.buffer[HEADER.size : HEADER.size + size])
        del self.buffer[: HEADER.size + size]
        return op, payload

    def close(self) -> None:
        """Close both descriptors, once: a descriptor number closed twice may by then be another file's."""
        for fd in (self.read_fd, self.write_fd):
            if fd >= 0:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self.read_fd = self.write_fd = -1


# The hot path's array headers, by dtype and shape (a job sends a few shapes over and over): building one costs more
# than the bytes after it. Bounded, as the child's messages decide what the parent's table holds.
_ENCODED: dict[tuple[np.dtype, tuple[int, ...]], bytes] = {}
_DECODED: dict[bytes, tuple[np.dtype, tuple[int, ...]]] = {}
_HEADERS_KEPT = 64


def encode_array(array: np.ndarray) -> bytes:
    head = _ENCODED.get((array.dtype, array.shape))
    if head is None:
        head = ARRAY.pack(array.dtype.str.encode(), array.ndim) + struct.pack(f"<{array.ndim}q", *array.shape)
        if len(_ENCODED) < _HEADERS_KEPT:
            _ENCODED[array.dtype, array.shape] = head
    return head + array.tobytes()  # C order, whatever the array's own


def decode_array(payload: bytes, offset: int = 0) -> np.ndarray:
    end = offset + ARRAY.size + 8 * payload[offset + ARRAY.size - 1]  # the header ends after ndim int64s
    head = payload[offset:end]
    known = _DECODED.get(head)
    if known is None:
        code, ndim = ARRAY.unpack_from(head)
        dtype = np.dtype(code.rstrip(b"\0").decode())
        if dtype.kind not in "biuf":
            raise ValueError(f"not a numeric array: {dtype}")
        known = dtype, struct.unpack_from(f"<{ndim}q", head, ARRAY.size)
        if len(_DECODED) < _HEADERS_KEPT:
            _DECODED[head] = known
    dtype, shape = known
    return np.frombuffer(payload, dtype, offset=end).reshape(shape).copy()


def encode_value(value: Any) -> bytes:
    """An action or observation: raw bytes for an array or numpy scalar (kept a scalar), else pickled."""
    if type(value) is np.ndarray and value.dtype.kind in "biuf":
        return b"a" + encode_array(value)
    if isinstance(value, np.integer | np.floating | np.bool_):
        return b"s" + encode_array(np.asarray(value))
    return b"p" + pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)


def decode_value(payload: bytes, offset: int = 0, safe: bool = False) -> Any:
    """`encode_value`'s value; `safe` (the harness reading the child) unpickles plain data only."""
    kind = payload[offset : offset + 1]
    if kind == b"a":
        return decode_array(payload, offset + 1)
    if kind == b"s":
        return decode_array(payload, offset + 1)[()]
    return (plain_loads if safe else pickle.loads)(payload[offset + 1 :])


def encode_step(result: tuple[Any, Any, Any, Any, dict]) -> tuple[int, bytes]:
    """An env step's result: raw bytes where it has the plain types (an array, a float, two bools, an empty info),
    pickled otherwise, so that the child gets back exactly the objects the env returned."""
    obs, reward, terminated, truncated, info = result
    if (
        type(obs) is np.ndarray
        and type(reward) is float
        and type(terminated) is bool
        and type(truncated) is bool
        and type(info) is dict
        and not info
    ):
        return STEP_REPLY, STEP_HEAD.pack(terminated | truncated << 1, reward) + encode_value(obs)
    return STEP_PICKLED, pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)


def decode_step(op: int, payload: bytes) -> tuple[Any, float, bool, bool, dict]:
    if op == STEP_PICKLED:
        return pickle.loads(payload)
    flags, reward = STEP_HEAD.unpack_from(payload)
    return decode_value(payload, STEP_HEAD.size), reward, bool(flags & 1), bool(flags & 2), {}


class _PlainData(pickle.Unpickler):
    """Unpickles only plain data (numbers, strings, containers, numpy arrays and scalars): what the child sends
    cannot run code in the harness."""

    ALLOWED = (
        {("builtins", name) for name in ("complex", "set", "frozenset", "slice", "range", "bytearray")}
        | {
            (module, name)
            for module in ("numpy.core.multiarray", "numpy._core.multiarray")
            for name in ("_reconstruct", "scalar")
        }
        | {("numpy", "ndarray"), ("numpy", "dtype"), ("collections", "OrderedDict")}
    )

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in self.ALLOWED and not (module == "numpy" and name.startswith("dtypes")):
            raise pickle.UnpicklingError(f"{module}.{name} is not plain data")
        return super().find_class(module, name)


def _fingerprint(payload: bytes) -> dict[str, str | None]:
    """The child's code fingerprint (JSON): names and digests, nothing else."""
    value = json.loads(payload)
    if not (isinstance(value, dict) and all(isinstance(v, str | None) for v in value.values())):
        raise ValueError("not a code fingerprint")
    return {str(k): v for k, v in value.items()}


def plain_loads(data: bytes) -> Any:
    return _PlainData(io.BytesIO(data)).load()


def to_child(value: Any) -> bytes:
    return pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)


def tensors_to_bytes(value: Any) -> bytes:
    """Tensors and plain containers (a state, the random states, `bench check`'s probes), as checkpoints hold them
    (pickle cannot carry tensors that torch's weights_only loaded: their storages have no dtype)."""
    buffer = io.BytesIO()
    torch.save(value, buffer)
    return buffer.getvalue()


def tensors_from_bytes(data: bytes) -> Any:
    """`tensors_to_bytes`'s value, loaded as checkpoints are (torch's weights_only: no code runs)."""
    return torch.load(io.BytesIO(data), weights_only=True)


def decode_env_request(payload: bytes, envs: list) -> tuple[Any, Any]:
    """The env a request names and its argument (an action; a reset's seed and options)."""
    (index,) = ENV_INDEX.unpack_from(payload)
    if index >= len(envs):
        raise ProtocolViolation(f"the algorithm asked for training env {index}; it made {len(envs)}")
    return envs[index], decode_value(payload, ENV_INDEX.size, safe=True)


def protected_folders(dataset_root: Path | None, dataset: Path, checkpoint: Path | None) -> dict[str, str]:
    """What the algorithm's process may not open, and why: the datasets (shipped and the job's), the results (the
    checkpoint's folder's parent) and this checkout's reports, and the sources of the env implementations."""
    from benchmark.data.datasets import default_root
    from benchmark.provenance import REPOSITORY

    data = "the datasets are the harness's; the demonstrations come from context.demonstrations"
    results = "the results are the harness's"
    folders = {str(dataset_root or default_root()): data, str(dataset): data, str(REPOSITORY / "datasets"): data}
    folders[str(REPOSITORY / "reports")] = results
    if checkpoint is not None:  # results/<suite>/_checkpoints/<job id>.pt: the results are its folder's parent
        folders[str(checkpoint.parent.parent if checkpoint.parent.name == "_checkpoints" else checkpoint.parent)] = (
            results
        )
    for package in ("gymnasium.envs.classic_control", "gymnasium.envs.box2d", "gymnasium.envs.mujoco", "mujoco"):
        with contextlib.suppress(ImportError, ValueError):
            if (spec := importlib.util.find_spec(package)) is not None and spec.submodule_search_locations:
                for folder in spec.submodule_search_locations:
                    folders[folder] = "an env implementation: training envs come from context.make_env()"
    return folders


def seed_everything(seed: int) -> None:
    """Seed random, numpy and torch in the algorithm's process, one torch thread (the executors' one core per job)."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(1)


# ------------------------------------------------------------------------------------------------ the parent's side

# What every job's child imports before the plugin: its fork server imports them once.
CHILD_PRELOAD = (
    "stable_baselines3",
    "benchmark.provenance",
    "benchmark.execution.checkpoints",
    "benchmark.plugin.registry",
)


def fork_server() -> forkserver.ForkServer:
    """This process's fork server of job children (benchmark.execution.forkserver), started on first use."""
    return forkserver.shared(f"{__name__}:child_main", (__name__, *CHILD_PRELOAD))


class Sandbox:
    """The child process of one job, seen from the harness.

    Args:
        setup: what the child gets (see `child_main`).
        serve: answers the child's requests: (opcode, payload) -> (opcode, payload) to send back.
        on_log: receives each diagnostic (name, value) the algorithm logs.
        environment: extra environment variables of the child (its temp dir)."""

    def __init__(
        self,
        setup: dict[str, Any],
        serve: Callable[[int, bytes], tuple[int, bytes]],
        on_log: Callable[[str, float], None],
        environment: dict[str, str] | None = None,
    ) -> None:
        self.serve, self.on_log, self.algorithm = serve, on_log, setup["algorithm"]
        self.code: dict[str, str | None] | None = None  # the fingerprint of the code the child ran (its own imports)
        from_parent, to_child = os.pipe()
        from_child, to_parent = os.pipe()
        self.channel = Channel(from_child, to_child)
        try:
            self.process = fork_server().start(from_parent, to_parent, environment or {})
        except BaseException:  # a timeout or Ctrl-C while it starts: the child, if any, is the server's to end
            self.channel.close()
            raise
        finally:
            os.close(from_parent)
            os.close(to_parent)
        self.channel.send_object(SETUP, setup)

    def _next(self) -> tuple[int, bytes]:
        """The child's next message that is not a one-way note; a refusal or an error raises here."""
        while True:
            try:
                op, payload = self.channel.recv()
            except EOFError:
                code = self.process.wait()
                status = "unknown: its fork server ended" if code is None else code
                raise ChildFailed(
                    f"AlgorithmDied: the algorithm's process ended without a word (exit status {status})", ""
                ) from None
            if op == LOG:
                (value,) = LOG_VALUE.unpack_from(payload)
                self.on_log(payload[LOG_VALUE.size :].decode(errors="replace"), value)
            elif op == CODE:
                self.code = _fingerprint(payload)
            elif op == VIOLATION:
                raise ProtocolViolation(payload.decode(errors="replace"))
            elif op == ERROR:
                line, _, text = payload.decode(errors="replace").partition("\0")
                raise ChildFailed(line, text)
            else:
                return op, payload

    def run(self) -> None:
        """Serve the child's requests until its `learn()` returns."""
        while True:
            op, payload = self._next()
            if op == LEARNED:
                return
            if op == ANSWER:
                self._refuse("answered a question it was not asked")
            self.channel.send(*self.serve(op, payload))

    def ask(self, op: int, payload: bytes = b"") -> bytes:
        """Ask the child (PREDICT, STATE, INSPECT) and return its answer. It may ask for the expert's actions meanwhile
        (the `expert` reference predicts with them), and use the envs only while it is inspected (a fresh instance
        is built then): stepping them while it is asked for actions or its state is refused."""
        self.channel.send(op, payload)
        while True:
            reply, answer = self._next()
            if reply == ANSWER:
                return answer
            if reply not in (EXPERT, *((MAKE_ENV, RESET, STEP, CLOSE) if op == INSPECT else ())):
                self._refuse(f"sent request {reply} while the harness asked it for {op}")
            self.channel.send(*self.serve(reply, answer))

    def predict(self, observations: np.ndarray) -> np.ndarray:
        return np.asarray(decode_value(self.ask(PREDICT, encode_value(observations)), safe=True))

    def _refuse(self, what: str) -> None:
        raise ProtocolViolation(f"algorithm {self.algorithm!r} {what}")

    def close(self) -> None:
        """Let the child exit (or kill it, if it does not within a few seconds) and close the channel."""
        try:
            if self.process.running():
                self.channel.send(FINISH)
                self.process.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            pass
        finally:
            self.kill()

    def kill(self) -> None:
        self.process.kill()
        self.channel.close()


# ------------------------------------------------------------------------------------------------ the child's side


class _Child:
    """The child's end: requests to the harness, answering its questions while one is pending."""

    def __init__(self, channel: Channel) -> None:
        self.channel = channel
        self.algorithm: Any = None
        self.inspect: Callable[[int], dict[str, Any]] | None = None

    def request(self, op: int, payload: bytes = b"") -> tuple[int, bytes]:
        self.channel.send(op, payload)
        return self.serve_until_reply()

    def serve_until_reply(self) -> tuple[int, bytes]:
        from benchmark.execution.checkpoints import random_states

        while True:
            op, payload = self.channel.recv()
            if op == PREDICT:
                actions = self.algorithm.predict(decode_value(payload))
                self.channel.send(ANSWER, encode_value(actions))
            elif op == STATE:
                self.channel.send(ANSWER, tensors_to_bytes((self.algorithm.state(), random_states())))
            elif op == INSPECT:
                self.channel.send(ANSWER, tensors_to_bytes(self.inspect(int(payload)) if self.inspect else None))
            else:
                return op, payload


def _proxy_env_class(child: _Child) -> type:
    import gymnasium as gym

    from benchmark.plugin.protocol import BudgetExhausted

    class HarnessEnv(gym.Env):
        """A training env of the harness, reached over the channel: every step is counted there."""

        def __init__(self, index: int, observation_space: gym.Space, action_space: gym.Space) -> None:
            self._index = index
            self.observation_space, self.action_space = observation_space, action_space

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
            _, payload = child.request(RESET, ENV_INDEX.pack(self._index) + encode_value((seed, options)))
            return pickle.loads(payload)  # the harness's reply: the child trusts its parent, not the other way

        def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
            op, payload = child.request(STEP, ENV_INDEX.pack(self._index) + encode_value(action))
            if op == BUDGET:
                raise BudgetExhausted(payload.decode())
            return decode_step(op, payload)

        def close(self) -> None:
            child.request(CLOSE, ENV_INDEX.pack(self._index))

    return HarnessEnv


def inspection(cls: type, algorithm: Any, steps: int) -> dict[str, Any]:
    """`bench check`'s probes of the trained algorithm: its state, its actions on every demonstration state, the same
    from a fresh instance given that state, and what it was given."""
    demonstrations = algorithm.context.demonstrations
    observations = np.concatenate(demonstrations.observations)

    def actions(of: Any) -> torch.Tensor:
        return torch.as_tensor(np.asarray(of.predict(observations)))

    probes = {
        "state": _as_tensors(trained := algorithm.state()),
        "actions": actions(algorithm),
        "expert_actions": demonstrations.actions is not None,
        "expert_policy": algorithm.context.expert_policy is not None,
        "states": len(observations),
        "trajectories": demonstrations.trajectories,
        "subsample": demonstrations.subsample,
        "demonstrations": {
            "indices": list(demonstrations.indices),
            "observations": [torch.as_tensor(states) for states in demonstrations.observations],
            "actions": None
            if demonstrations.actions is None
            else [torch.as_tensor(acts) for acts in demonstrations.actions],
        },
    }
    if probes["state"] is not None:
        fresh = cls(algorithm.context)
        fresh.load_state(trained, steps)
        probes["restored_state"], probes["restored_actions"] = _as_tensors(fresh.state()), actions(fresh)
    return probes


def _as_tensors(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return torch.from_numpy(value.copy())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {key: _as_tensors(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_as_tensors(item) for item in value]
    return value


def child_main(read_fd: int, write_fd: int) -> None:
    """The child: setup, guard, build, learn, then answer until told to finish.

    SETUP holds: algorithm (the registered name), capabilities (their values, as the harness grants them), params
    (a dict), demonstrations, observation_space, action_space, horizon, seed, budget, protected (folders), resume
    (None, or state, random and steps of a checkpoint) and inspect (whether `bench check` will ask)."""
    channel = Channel(read_fd, write_fd)
    child = _Child(channel)
    try:
        _op, payload = channel.recv()
        setup = pickle.loads(payload)  # from the harness (spaces, demonstrations): trusted here
        sys.path[:0] = [p for p in setup["path"] if p not in sys.path]  # where the parent found the plugin
        seed_everything(setup["seed"])
        import stable_baselines3  # noqa: F401  (the learners' imports, not timed as the plugin's own)

        from benchmark import provenance
        from benchmark.execution import guard
        from benchmark.execution.checkpoints import restore_random_states
        from benchmark.plugin import registry
        from benchmark.plugin.protocol import BudgetExhausted, TrainingContext

        write, frame = os.write, HEADER.pack

        def tell(op: int, message: str) -> None:
            data = message.encode()
            try:
                write(write_fd, frame(op, len(data)) + data)
            except OSError:
                os._exit(70)  # the harness cannot be told: end here rather than go on unreported

        infrastructure = set(sys.modules)
        guard.install(setup["algorithm"], setup["protected"], lambda message: tell(VIOLATION, message))
        proxy = _proxy_env_class(child)
        guard.allow_env(proxy)
        if setup["module"] != "__main__":
            importlib.import_module(setup["module"])  # registers a class defined outside the registry's reach
        cls = registry.get(setup["plugin"])
        observation_space, action_space = setup["observation_space"], setup["action_space"]

        def make_env() -> Any:
            _, reply = child.request(MAKE_ENV)
            return proxy(int(pickle.loads(reply)), observation_space, action_space)

        def expert_policy(observations: np.ndarray) -> np.ndarray:
            return decode_value(child.request(EXPERT, encode_value(np.asarray(observations)))[1])

        def log(name: str, value: float) -> None:
            channel.send(LOG, LOG_VALUE.pack(float(value)) + str(name).encode())

        context = TrainingContext(
            make_env=make_env,
            observation_space=observation_space,
            action_space=action_space,
            horizon=setup["horizon"],
            demonstrations=setup["demonstrations"],
            seed=setup["seed"],
            budget=setup["budget"],
            params=cls.Params.model_validate(setup["params"], strict=False),
            expert_policy=expert_policy if "expert_policy" in setup["capabilities"] else None,
            log=log,
        )
        algorithm = child.algorithm = cls(context)
        if setup["resume"] is not None:
            resume = tensors_from_bytes(setup["resume"])
            algorithm.load_state(resume["algorithm"], resume["steps"])
            restore_random_states(resume["random"])
        if setup["inspect"]:
            child.inspect = lambda steps: inspection(cls, algorithm, steps)
        with contextlib.suppress(BudgetExhausted):
            algorithm.learn()
        # The fingerprint of the code this process ran: the files as it imported them (a long run's checkout may be
        # edited meanwhile), and what it imported at run time, by import statements or importlib alike (importlib
        # raises no audit event), of its own package and of algorithms/.
        parents = {setup["module"].rsplit(".", i)[0] for i in range(1, setup["module"].count(".") + 1)}
        imported = sorted(
            module
            for module in set(sys.modules) - infrastructure - parents  # a package is imported with its module
            if module.partition(".")[0] in provenance.tracked_packages(cls)
        )
        tell(CODE, json.dumps(provenance.code_fingerprint(cls, tuple(imported))))
        channel.send(LEARNED)
        while child.serve_until_reply()[0] != FINISH:
            pass
    except BaseException as error:  # everything the plugin raises goes to the harness, in one line and in full
        with contextlib.suppress(OSError):
            channel.send(ERROR, f"{type(error).__name__}: {error}\0{traceback.format_exc()}".encode())
        os._exit(1)
    os._exit(0)  # no interpreter teardown: nothing of the plugin's runs after the job
