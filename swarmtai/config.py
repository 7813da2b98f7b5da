"""Run configuration: typed, frozen sections, presets from experiments.toml, overrides.

A configuration has five sections:

- ``run`` -- task, generations, trials, post-evaluation trials, seed;
- ``neat`` -- :class:`swarmtai.neat.config.NeatConfig` (docs/evolution.md);
- ``search`` -- the scoring mode and its parameters (docs/evolution.md);
- ``sim`` -- :class:`swarmtai.world.params.SimParams` (robots, sensors, energy; docs/model.md);
- ``log`` -- rerun recording and progress output.

Presets live in ``experiments.toml`` (:mod:`swarmtai.presets` reads them): each is a table
with an optional ``inherit`` (another preset), ``description``, ``abstract`` (a base that is
not listed) and the sections above. Unknown sections or keys, wrong types and out-of-range values
are errors naming the key.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmtai.behaviours import BEHAVIOURS, behaviours_for, get_behaviour
from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import tomllib
from swarmtai.neat.config import NeatConfig
from swarmtai.presets import load_presets, resolve_preset
from swarmtai.search.strategies import (
    OPTION_OWNERS,
    STRATEGIES,
    SearchContext,
    Strategy,
    get_strategy,
)
from swarmtai.search.weighting import SCALINGS
from swarmtai.tasks import TASKS
from swarmtai.tasks.base import TRIAL_MEANS
from swarmtai.typed import section_from_dict, section_to_dict
from swarmtai.world.layout import MAX_ROBOTS
from swarmtai.world.params import SimParams

TASK_BEHAVIOURS = {name: behaviours_for(name) for name in TASKS}
PLACEMENTS = ("individual", "shared")


@dataclass(frozen=True)
class RunSection:
    """What to run: task, budget, seed (paper §3.1-3.2, §4.1-4.2)."""

    task: str = "sharing"
    robots: int = 0
    """Robots per arena; 0 means the paper's (7 for aggregation, 5 for sharing)."""
    generations: int = 400
    trials: int = 10
    post_trials: int = 100
    """The generation's highest-fitness individual is re-evaluated in this many fresh trials."""
    placements: str = "individual"
    """``individual``: every genome gets its own random trial placements, as every evaluation
    draws fresh ones in the original code (``SimpleSimulationBuilder``); ``shared``: all genomes
    of a generation share the same ``trials`` placements."""
    seed: int = 0
    trial_mean: str = "harmonic"
    """How a genome's trial fitnesses combine into its fitness (and the post-evaluation's):
    ``harmonic``, the paper's (§3.1 for aggregation; for sharing "similarly", §4.2), or
    ``arithmetic``, the original code's default (docs/evolution.md, "Combining the trials")."""

    def __post_init__(self) -> None:
        if self.task not in TASK_BEHAVIOURS:
            raise SwarmtaiError(
                f"run.task must be one of {', '.join(TASK_BEHAVIOURS)}, got {self.task!r}"
            )
        for name, top in (
            ("generations", 1_000_000),
            ("trials", 100_000),
            ("post_trials", 100_000),
        ):
            if not 1 <= getattr(self, name) <= top:
                raise SwarmtaiError(f"run.{name} must be in 1..{top}, got {getattr(self, name)}")
        if self.placements not in PLACEMENTS:
            raise SwarmtaiError(
                f"run.placements must be one of {', '.join(PLACEMENTS)}, got {self.placements!r}"
            )
        if self.trial_mean not in TRIAL_MEANS:
            raise SwarmtaiError(
                f"run.trial_mean must be one of {', '.join(TRIAL_MEANS)}, got {self.trial_mean!r}"
            )
        if self.seed < 0:
            raise SwarmtaiError(f"run.seed must be >= 0, got {self.seed}")
        if self.robots != 0 and not 2 <= self.robots <= MAX_ROBOTS:
            raise SwarmtaiError(
                f"run.robots must be 0 (the paper's) or 2..{MAX_ROBOTS}, got {self.robots}"
            )


def _every_strategy_options() -> dict[str, Any]:
    return {name: strategy.Options() for name, strategy in STRATEGIES.items()}


@dataclass(frozen=True)
class SearchSection:
    """What NEAT selects on (docs/evolution.md): the strategy (``mode``), the behaviour novelty
    is computed on and how, and every registered strategy's options
    (:mod:`swarmtai.search.strategies`), read as ``search.KEY`` (``search.rho``)."""

    mode: str = "fitness"
    behaviour: str = "simple"
    """The behaviour characterisation novelty is computed on (cm, cl, cmcl / simple, extra, and
    on both tasks state-count and average-state: swarmtai.behaviours)."""
    behaviour_options: dict[str, Any] = field(default_factory=dict)
    """The measure's own options (state-count: every, bins, cutoff, distance; average-state:
    every, windows); unset keys keep the measure's defaults."""
    behaviour_weights: tuple[float, ...] = ()
    """Manual weights, one per component of a vector behaviour (empty: none;
    swarmtai.search.weighting)."""
    behaviour_scaling: str = "none"
    """none, or archive-spread: each component divided by its range over population and archive."""
    k: int = 15
    archive_probability: float = 0.02
    knn: str = "auto"
    """auto (BallTree below 20 dimensions, brute force from 20 up), balltree or brute."""
    strategy_options: dict[str, Any] = field(default_factory=_every_strategy_options)
    """Strategy name -> its options (its ``Options`` dataclass); not a key of the file: each
    option is its own key of ``[search]``."""

    def __post_init__(self) -> None:
        get_strategy(self.mode)
        if self.knn not in ("auto", "balltree", "brute"):
            raise SwarmtaiError(f"search.knn must be auto, balltree or brute, got {self.knn!r}")
        if self.k < 1:
            raise SwarmtaiError(f"search.k must be >= 1, got {self.k}")
        if self.behaviour_scaling not in SCALINGS:
            raise SwarmtaiError(
                f"search.behaviour_scaling must be one of {', '.join(SCALINGS)}, "
                f"got {self.behaviour_scaling!r}"
            )
        if any(w < 0 for w in self.behaviour_weights):
            raise SwarmtaiError("search.behaviour_weights must be >= 0")
        if not 0.0 <= self.archive_probability <= 1.0:
            raise SwarmtaiError(
                f"search.archive_probability must lie in [0, 1], got {self.archive_probability}"
            )
        for name, strategy in STRATEGIES.items():  # another strategy's own options: unset
            if name == self.mode:
                continue
            defaults, given = strategy.Options(), self.strategy_options[name]
            for key in strategy.exclusive_keys():
                if getattr(given, key) != getattr(defaults, key):
                    raise SwarmtaiError(f"search.{key} applies to search.mode = {name}")

    def __getattr__(self, key: str) -> Any:
        """A strategy option by its key (``search.pmcns_percentile``)."""
        owner = OPTION_OWNERS.get(key)
        if owner is None or key == "strategy_options":
            raise AttributeError(key)
        return getattr(self.strategy_options[owner], key)

    @property
    def options(self) -> Any:
        """The options of the run's strategy."""
        return self.strategy_options[self.mode]

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> SearchSection:
        """The section from the keys of ``[search]`` (its own and every strategy's)."""
        if not isinstance(values, Mapping):
            raise SwarmtaiError("[search] must be a table of keys")
        own = {k: v for k, v in values.items() if k not in OPTION_OWNERS}
        search = section_from_dict(
            cls, own, "search", also_known=tuple(OPTION_OWNERS), hidden=("strategy_options",)
        )
        options: dict[str, Any] = {
            name: section_from_dict(
                strategy.Options,
                {k: v for k, v in values.items() if OPTION_OWNERS.get(k) == name},
                "search",
            )
            for name, strategy in STRATEGIES.items()
        }
        return dataclasses.replace(search, strategy_options=options)

    def to_dict(self) -> dict[str, Any]:
        """The keys of ``[search]`` in the order config.toml has listed them since the first run
        format: the common keys, the first format's strategies' options, ``knn``; then the
        options of a later strategy when it is the run's (another's are at their defaults)."""
        common = section_to_dict(self)
        common.pop("strategy_options")
        knn = common.pop("knn")
        out = dict(common)
        for name, strategy in STRATEGIES.items():
            if strategy.format_1:
                out.update(section_to_dict(self.strategy_options[name]))
        out["knn"] = knn
        if not STRATEGIES[self.mode].format_1:
            out.update(section_to_dict(self.options))
        return out

    def strategy(self, generations: int) -> Strategy:
        """A fresh instance of the run's strategy for a run of ``generations`` generations."""
        measure = BEHAVIOURS[self.behaviour]
        context = SearchContext(
            measure=measure,
            behaviour_options=measure.options(self.behaviour_options),
            weights=self.behaviour_weights,
            scaling=self.behaviour_scaling,
            k=self.k,
            archive_probability=self.archive_probability,
            knn=self.knn,
            generations=generations,
        )
        return STRATEGIES[self.mode](context, self.options)


@dataclass(frozen=True)
class LogSection:
    """Observers of the loop."""

    rerun: bool = True
    """Write run.rrd (skipped with a note when rerun-sdk is not installed)."""
    trajectories_every: int = 10
    """Log the best genome's trajectories (one trial) every this many generations (0: never)."""
    progress: bool = True

    def __post_init__(self) -> None:
        if self.trajectories_every < 0:
            raise SwarmtaiError(
                f"log.trajectories_every must be >= 0, got {self.trajectories_every}"
            )


SECTIONS: dict[str, type] = {
    "run": RunSection,
    "neat": NeatConfig,
    "search": SearchSection,
    "sim": SimParams,
    "log": LogSection,
}


@dataclass(frozen=True)
class Config:
    """A resolved run configuration."""

    preset: str = ""
    description: str = ""
    run: RunSection = field(default_factory=RunSection)
    neat: NeatConfig = field(default_factory=NeatConfig)
    search: SearchSection = field(default_factory=SearchSection)
    sim: SimParams = field(default_factory=SimParams)
    log: LogSection = field(default_factory=LogSection)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"preset": self.preset, "description": self.description}
        for name in SECTIONS:
            section = getattr(self, name)
            out[name] = section.to_dict() if name == "search" else section_to_dict(section)
        return out

    @classmethod
    def from_dict(cls, obj: Mapping[str, Any]) -> Config:
        """Build and check a configuration from plain data (a preset or config.toml)."""
        unknown = sorted(set(obj) - {*SECTIONS, "preset", "description"})
        if unknown:
            raise SwarmtaiError(f"unknown section [{unknown[0]}]")
        sections: dict[str, Any] = {
            name: SearchSection.from_dict(obj.get(name, {}))
            if name == "search"
            else section_from_dict(kind, obj.get(name, {}), name)
            for name, kind in SECTIONS.items()
        }
        config = cls(
            preset=str(obj.get("preset", "")),
            description=str(obj.get("description", "")),
            **sections,
        )
        check_behaviour(config)
        return config


def check_behaviour(config: Config) -> None:
    """The run's behaviour measure exists for its task, its options are valid, it can be
    computed for the run's trials, and the weights and scaling fit it (user errors)."""
    from swarmtai.tasks import get_task

    s = config.search
    behaviour = get_behaviour(s.behaviour, config.run.task)
    options = behaviour.options(s.behaviour_options)
    behaviour.check(options, config.sim)
    behaviour.check_task(options, get_task(config.run.task, config.run.robots))
    task = get_task(config.run.task, config.run.robots)
    size = behaviour.dimension(options, config.sim, task)
    STRATEGIES[s.mode].check(s.options, size)
    if s.behaviour_weights or s.behaviour_scaling != "none":
        if size is None:
            raise SwarmtaiError(
                f"search.behaviour_weights and behaviour_scaling apply to vector behaviours, "
                f"not to {s.behaviour} (sparse counts)"
            )
        if s.behaviour_weights and len(s.behaviour_weights) != size:
            raise SwarmtaiError(
                f"search.behaviour_weights holds {len(s.behaviour_weights)} weights; "
                f"b_{s.behaviour} has {size} components here"
            )


def parse_override(item: str) -> tuple[str, str, Any]:
    """``section.key=value`` -> (section, key, value); the value is read as TOML (so
    ``0.5``, ``true``, ``"text"``), and a bare word that is not TOML is taken as a string."""
    if "=" not in item or "." not in item.split("=", 1)[0]:
        raise SwarmtaiError(f"override '{item}' must look like section.key=value")
    target, raw = item.split("=", 1)
    section, key = target.strip().split(".", 1)
    if section not in SECTIONS:
        raise SwarmtaiError(f"override '{item}': unknown section [{section}]")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return section, key.strip(), value


SHORTCUTS = {
    "run.seed": "--seed",
    "run.generations": "--generations",
    "neat.population": "--population",
    "run.trials": "--trials",
    "sim.steps": "--steps",
}
"""The command-line options that stand for a key (for the message when both are given)."""


def apply_overrides(
    data: dict[str, Any],
    overrides: Sequence[str] = (),
    shortcuts: Mapping[str, Any] | None = None,
    sections: Sequence[str] = tuple(SECTIONS),
) -> dict[str, Any]:
    """Write ``--set section.key=value`` overrides, then shortcut options (``section.key`` ->
    value, None: not given), into the section tables of ``data``; ``section.key.inner=value``
    sets one key of a table-valued key (``search.behaviour_options.bins=3``). A key given
    twice, by two overrides or an override and a shortcut (or a table and one of its keys), is
    an error, and so is a section outside ``sections`` or a section of ``data`` that is not a
    table."""
    given: dict[str, str] = {}

    def put(section: str, key: str, value: Any, how: str) -> None:
        if section not in sections:
            raise SwarmtaiError(f"{how}: only {', '.join(s + '.KEY' for s in sections)} here")
        table = data.setdefault(section, {})
        if not isinstance(table, dict):
            raise SwarmtaiError(f"[{section}] must be a table of keys")
        target = f"{section}.{key}"
        for other in given:  # the same key, or a table and one of its keys
            if target == other or target.startswith(other + ".") or other.startswith(target + "."):
                shown = min(target, other, key=len)
                raise SwarmtaiError(
                    f"{how} and {given[other]} both set {shown}: one key given twice; give one"
                )
        given[target] = how
        *outer, last = key.split(".")
        for name in outer:  # search.behaviour_options.bins: a key of a table-valued key
            inner = table.setdefault(name, {})
            if not isinstance(inner, dict):
                raise SwarmtaiError(f"{how}: {section}.{name} is not a table of keys")
            table = inner
        table[last] = value

    for item in overrides:
        section, key, value = parse_override(item)
        put(section, key, value, f"--set {item}")
    for target, value in (shortcuts or {}).items():
        if value is not None:
            section, key = target.split(".")
            put(section, key, value, SHORTCUTS.get(target, target))
    return data


def build_config(
    preset: str,
    overrides: Sequence[str] = (),
    shortcuts: Mapping[str, Any] | None = None,
    presets_file: Path | None = None,
) -> Config:
    """Resolve a preset, apply ``--set`` overrides and shortcut options, and check it all."""
    data = resolve_preset(preset, load_presets(presets_file))
    return Config.from_dict(apply_overrides(data, overrides, shortcuts))


def run_config(
    preset: str,
    overrides: Sequence[str] = (),
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    trials: int | None = None,
) -> Config:
    """The configuration of a new run of ``preset``, as ``swarmtai evolve`` and
    :func:`swarmtai.api.evolve` build it: the overrides, then the shortcut values (None: not
    given), refused when its batches or checkpoints cannot fit
    (:func:`swarmtai.resources.check_resources`)."""
    from swarmtai.resources import check_resources

    shortcuts = {
        "run.seed": seed,
        "run.generations": generations,
        "neat.population": population,
        "run.trials": trials,
    }
    config = build_config(preset, overrides, shortcuts)
    check_resources(config)
    return config


def preset_size(name: str) -> tuple[str, float]:
    """``400 gen x 200 genomes x 10 trials x 2500 steps`` and the run's estimated seconds on
    one core (:func:`swarmtai.resources.estimate_seconds`)."""
    from swarmtai.resources import estimate_seconds

    config = build_config(name)
    size = (
        f"{config.run.generations} gen x {config.neat.population} genomes x "
        f"{config.run.trials} trials x {config.sim.steps} steps"
    )
    return size, estimate_seconds(config)
