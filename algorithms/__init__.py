"""Algorithm plugins of cbirl-bench. Each module registers its classes with `benchmark.registry.register`.

BUILTIN maps every built-in name to the module that registers it, so that the registry imports a module (and its
dependencies) only when a suite names one of its algorithms.
"""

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
