"""The algorithm registry: built-ins register with a decorator, other packages through entry points.

A third-party package declares, in its pyproject.toml,

    [project.entry-points."bench.algorithms"]
    mine = "my_pkg.algo:MyAlgorithm"

Everything is loaded lazily by name, so a suite that does not use an algorithm never imports its dependencies.
A name given twice (two built-ins, a built-in and a plugin, or two plugins) is an error, never a silent override.
"""

from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import TypeVar

from benchmark import provenance
from benchmark.plugin.protocol import Algorithm, Capability

ENTRY_POINT_GROUP = "bench.algorithms"
REFERENCES = ("random", "expert", "rl")
"""The reference algorithms (algorithms/references.py): the levels scores are read against, not methods."""
A = TypeVar("A", bound=type[Algorithm])

_registered: dict[str, type[Algorithm]] = {}


class RegistryError(LookupError):
    """An unknown or duplicated algorithm name, or a plugin that is not an Algorithm."""


def register(name: str) -> Callable[[A], A]:
    """Class decorator: register a built-in algorithm under `name`."""

    def decorate(cls: A) -> A:
        _check_capabilities(name, cls)
        if name in _registered and _registered[name] is not cls:
            raise RegistryError(f"algorithm {name!r} registered twice: {_origin(_registered[name])} and {_origin(cls)}")
        cls.name = name  # type: ignore[attr-defined]
        _registered[name] = cls
        _pin_code(cls)
        return cls

    return decorate


def _check_capabilities(name: str, cls: type) -> None:
    """`capabilities` must be exactly a frozenset of Capability members: an object that answers yes to every
    question while it looks empty would get the reward and the expert's actions and not be marked privileged."""
    declared = getattr(cls, "capabilities", None)
    if type(declared) is not frozenset or not all(type(c) is Capability for c in declared):
        raise RegistryError(
            f"algorithm {name!r}: capabilities must be a frozenset of benchmark.plugin.protocol.Capability, "
            f"got {type(declared).__name__}"
        )


def privileged(cls: type[Algorithm]) -> bool:
    """Whether results of `cls` are marked as a privileged reference: it declares any capability."""
    return bool(cls.capabilities)


def _pin_code(cls: type) -> None:
    """Fingerprint the class's code as it is imported (provenance caches it): a job records this, not the files of a
    checkout edited later, while a long run's worker still runs the code it imported."""
    with contextlib.suppress(Exception):  # no source to read (defined in __main__): the job recording it fails then
        provenance.code_fingerprint(cls)


def _origin(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


# Every built-in name and the module of algorithms/ that registers it, so that the registry imports a module (and its
# dependencies) only when a suite names one of its algorithms.
BUILTIN: dict[str, str] = {
    "random": "algorithms.references",
    "expert": "algorithms.references",
    "rl": "algorithms.references",
    "cbirl": "algorithms.cbirl",
    "nearest-progress": "algorithms.nearest_progress",
    "bc": "algorithms.bc",
    "gaifo": "algorithms.gaifo",
    "gaifo-paper": "algorithms.gaifo",
    "gail": "algorithms.gail",
    "bco": "algorithms.bco",
    "density": "algorithms.density",
    "pwil": "algorithms.pwil",
    "waifo": "algorithms.waifo",
    "difo": "algorithms.difo",
}


def _plugins() -> dict[str, EntryPoint]:
    found: dict[str, EntryPoint] = {}
    for point in entry_points(group=ENTRY_POINT_GROUP):
        if point.name in found and found[point.name].value != point.value:
            raise RegistryError(
                f"algorithm {point.name!r} is declared by two plugins: {found[point.name].value} and {point.value}"
            )
        found[point.name] = point
    return found


def names() -> list[str]:
    return sorted({*BUILTIN, *_plugins(), *_registered})


def get(name: str) -> type[Algorithm]:
    """The algorithm class registered as `name`, importing its module on first use."""
    builtin, plugins = BUILTIN, _plugins()
    if name in builtin and name in plugins:
        raise RegistryError(
            f"algorithm {name!r} is both built in ({builtin[name]}) and a plugin ({plugins[name].value})"
        )
    if name not in _registered:
        if name in builtin:
            importlib.import_module(builtin[name])
        elif name in plugins:
            point = plugins[name]
            try:
                cls = point.load()
            except Exception as error:  # anything a broken plugin's import raises: a user error, in one line
                where = f"entry point {point.value!r}" + (f" of {point.dist.name}" if point.dist else "")
                raise RegistryError(
                    f"plugin {name!r} ({where}) failed to import: {type(error).__name__}: {error}"
                ) from None
            if not (isinstance(cls, type) and issubclass(cls, Algorithm)):
                raise RegistryError(
                    f"plugin {name!r} ({plugins[name].value}) is not a benchmark.plugin.protocol.Algorithm"
                )
            register(name)(cls)
        else:
            raise RegistryError(f"unknown algorithm {name!r}; known: {', '.join(names())}")
    if name not in _registered:
        raise RegistryError(f"module {builtin[name]} does not register algorithm {name!r}")
    return _registered[name]


@dataclass(frozen=True)
class AlgorithmInfo:
    name: str
    origin: str  # "built-in" or the plugin's distribution
    target: str  # module:Class
    capabilities: tuple[str, ...]
    summary: str


def describe() -> list[AlgorithmInfo]:
    """Every registered algorithm with where it comes from (imports them all); a plugin that fails to import is
    listed with its error."""
    plugins = _plugins()
    infos = []
    for name in names():
        dist = plugins[name].dist if name in plugins else None
        origin = f"plugin ({dist.name if dist else 'entry point'})" if name in plugins else "built-in"
        try:
            cls = get(name)
        except RegistryError as error:  # one broken plugin does not hide the others
            infos.append(
                AlgorithmInfo(name, origin, plugins[name].value if name in plugins else "?", (), f"BROKEN: {error}")
            )
            continue
        summary = (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else ""
        infos.append(AlgorithmInfo(name, origin, _origin(cls), tuple(c.value for c in cls.capabilities), summary))
    return infos
