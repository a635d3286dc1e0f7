"""The CB-IRL paper's own numbers, on its own scale, for the reports that set ours beside them.

    paper_results.json   the authors' references (random, expert): read off their data on mountain-car and acrobot,
                         measured with their own expert on lunar-lander and half-cheetah-discrete; which of our
                         algorithms and demonstrations follow the paper's protocol, and the final numbers
    authors_curves.json  the authors' whole learning curves: q25, median, q75 of the scaled return every 10k steps

Two scales: ours (random 0, the dataset's expert 1) and the authors' (random 0, their expert 1, with their
references). Where both references are known, any return or quantile converts exactly (the map is affine and
increasing); a domain without them (`references` None) leaves the authors' numbers on their scale alone.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

import numpy as np


@cache
def results() -> dict[str, Any]:
    return json.loads(resources.files("benchmark.reporting").joinpath("paper_results.json").read_text())


@cache
def curves() -> dict[str, Any]:
    return json.loads(resources.files("benchmark.reporting").joinpath("authors_curves.json").read_text())


def references(domain: str) -> tuple[float, float] | None:
    """The authors' (random, expert) returns on `domain`, or None where they are not known."""
    known = results()["references"].get(domain)
    return None if known is None else (known["random"], known["expert"])


def curve_of(algorithm: str, domain: str, trajectories: int, subsample: int) -> str | None:
    """The authors' curve that our `algorithm` with these demonstrations reproduces, if it follows the paper's
    protocol on `domain` (the paper's method under its name, not a variant).

    Args:
        algorithm: our algorithm's label.
        domain: the domain.
        trajectories: its demonstrations' trajectories.
        subsample: their subsample.

    Returns:
        "cbirl", "gaifo", or None."""
    for entry in results()["protocol"]:
        if (
            entry["algorithm"] == algorithm
            and domain in entry["domains"]
            and (entry["trajectories"], entry["subsample"]) == (trajectories, subsample)
        ):
            return entry["curve"]
    return None


def authors_at(curve: str, domain: str, step: int) -> tuple[float, float, float] | None:
    """The authors' (q25, median, q75) of `curve` at `step` on their scale, if they evaluated there."""
    data = curves()["curves"].get(domain)
    if data is None or step not in data["steps"]:
        return None
    i = data["steps"].index(step)
    return tuple(float(data[curve][q][i]) for q in ("q25", "median", "q75"))  # type: ignore[return-value]


def to_authors_scale(returns: np.ndarray, domain: str) -> np.ndarray | None:
    """Returns scaled with the authors' references, or None where those are not known."""
    known = references(domain)
    if known is None:
        return None
    random, expert = known
    return (np.asarray(returns, dtype=np.float64) - random) / (expert - random)


def authors_curve_on_our_scale(
    curve: str, domain: str, our_random: float, our_expert: float
) -> dict[str, np.ndarray] | None:
    """The authors' curve converted to our scale where their references are known, else on their own scale (the
    caller says which).

    Args:
        curve: "cbirl" or "gaifo".
        domain: the domain.
        our_random: our random reference return.
        our_expert: our expert reference return.

    Returns:
        steps, q25, median and q75 arrays, or None if they have no curve of that domain."""
    data = curves()["curves"].get(domain)
    if data is None:
        return None
    converted = {"steps": np.asarray(data["steps"])}
    known = references(domain)
    for q in ("q25", "median", "q75"):
        values = np.asarray(data[curve][q], dtype=np.float64)
        if known is not None:
            random, expert = known
            values = (random + values * (expert - random) - our_random) / (our_expert - our_random)
        converted[q] = values
    return converted
