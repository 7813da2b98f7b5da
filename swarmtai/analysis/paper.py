"""The paper's published numbers and claims, read from ``paper.toml`` (shipped with the package).

Gomes, Urbano & Christensen (2013) report three kinds of results that a reproduction can be
checked against: single numbers (the random-population anchors of §3.3 and §4.2), tables
(Tables 1-3) and statements of the text with a method pair, a direction and a p-value (§3.3-3.5,
§4.3-4.5, §5.4). Each entry names its source; :mod:`swarmtai.analysis.comparison` checks them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError

PAPER = Path(__file__).resolve().parent / "paper.toml"
KIND_FIELDS = {
    "greater": ("alpha",),
    "no_difference": ("alpha",),
    "greater_during": ("first", "last", "alpha"),
    "below": ("threshold",),
    "share_of_runs": ("threshold", "paper_share", "alpha"),
    "simpler": ("levels",),
    "concentrated": ("behaviour", "alpha"),
    "more_often": ("threshold", "alpha"),
}
"""The fields each kind of claim needs besides its methods."""
QUANTITIES = ("highest", "qd_score", "coverage")
"""What a two-sample claim compares per run (PaperClaim.quantity)."""
MEASURES = (
    "initial_best_fitness",
    "initial_post_fitness",
    "initial_survivor_share",
    "least_complexity",
    "least_complexity_generation",
    "paper_som_region",
)


@dataclass(frozen=True)
class PaperValue:
    """One number of the paper and how ours is measured."""

    id: str
    task: str
    source: str
    text: str
    paper: float
    measure: str
    method: str
    tolerance: float
    requires: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TableColumn:
    name: str
    method: str
    measure: str
    tolerance: float | None = None


@dataclass(frozen=True)
class PaperTable:
    """One of the paper's tables: rows of (key, value per column)."""

    id: str
    task: str
    source: str
    text: str
    key: str
    columns: tuple[TableColumn, ...]
    rows: tuple[tuple[Any, ...], ...]
    requires: dict[str, Any] = field(default_factory=dict)
    note: str = ""
    reading: str = "best"
    """For the complexity tables: which individuals the least complex one is sought among,
    each generation's best or all (:data:`swarmtai.analysis.complexity.READINGS`)."""


@dataclass(frozen=True)
class PaperClaim:
    """A statement of the paper's text, checked with a test (see paper.toml's header)."""

    id: str
    task: str
    source: str
    text: str
    kind: str
    methods: tuple[str, ...]
    alpha: float | None = None
    requires: dict[str, Any] = field(default_factory=dict)
    first: int | None = None
    last: int | None = None
    threshold: float | None = None
    below: bool = False
    paper_share: float | None = None
    levels: tuple[float, ...] = ()
    behaviour: str | None = None
    paper_model: dict[str, Any] | None = None
    """Per method, the paper's runs' highest fitness as a mixture of normal components
    ``[weight, mean, sd]`` (swarmtai.analysis.evidence.EffectModel), read from its figures."""
    model_source: str = ""
    """How ``paper_model`` was read from the paper."""
    reading: str = "best"
    """For ``simpler``: which individuals the least complex one is sought among (as the
    tables' ``reading``)."""
    quantity: str = "highest"
    """For ``greater`` and ``no_difference``: what is compared per run -- ``highest`` (its
    highest post-evaluated fitness), ``qd_score`` or ``coverage`` (over the task's
    quality-diversity grid, swarmtai.analysis.quality)."""


@dataclass(frozen=True)
class Paper:
    values: tuple[PaperValue, ...]
    tables: tuple[PaperTable, ...]
    claims: tuple[PaperClaim, ...]

    @property
    def entries(self) -> list[PaperValue | PaperTable | PaperClaim]:
        return [*self.values, *self.tables, *self.claims]


def _require(entry: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
    missing = [k for k in keys if not entry.get(k)]
    if missing:
        raise SwarmtaiError(f"{where}: entry {entry.get('id', '?')} lacks {', '.join(missing)}")


def load_paper(path: Path = PAPER) -> Paper:
    """Read and check ``paper.toml``: every entry has an id, a task, a source and a text; ids
    are unique; kinds, measures and the fields each kind needs are known."""
    from swarmtai.fileio import tomllib

    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SwarmtaiError(f"cannot read {path}: {exc}") from exc
    try:
        return _build(data, path)
    except TypeError as exc:  # an unknown or missing field
        raise SwarmtaiError(f"{path.name}: {exc}") from exc


def _build(data: dict[str, Any], path: Path) -> Paper:
    base = ("id", "task", "source", "text")
    values: list[PaperValue] = []
    tables: list[PaperTable] = []
    claims: list[PaperClaim] = []
    for entry in data.get("value", []):
        _require(entry, (*base, "measure", "method"), path.name)
        values.append(PaperValue(**entry))
    for entry in data.get("table", []):
        _require(entry, (*base, "key", "columns", "rows"), path.name)
        columns = tuple(TableColumn(**c) for c in entry["columns"])
        rows = tuple(tuple(r) for r in entry["rows"])
        if any(len(r) != len(columns) + 1 for r in rows):
            raise SwarmtaiError(f"{path.name}: {entry['id']} has a row of the wrong length")
        tables.append(PaperTable(**{**entry, "columns": columns, "rows": rows}))
    for entry in data.get("claim", []):
        _require(entry, (*base, "kind", "methods"), path.name)
        fields = {**entry, "methods": tuple(entry["methods"])}
        fields["levels"] = tuple(entry.get("levels", ()))
        claims.append(PaperClaim(**fields))
    paper = Paper(tuple(values), tuple(tables), tuple(claims))
    from swarmtai.analysis.complexity import READINGS

    items: list[PaperTable | PaperClaim] = [*paper.tables, *paper.claims]
    for item in items:
        if item.reading not in READINGS:
            raise SwarmtaiError(
                f"{path.name}: {item.id} has reading {item.reading!r} (known: "
                f"{', '.join(READINGS)})"
            )
    ids = [e.id for e in paper.entries]
    if len(set(ids)) != len(ids):
        raise SwarmtaiError(f"{path.name}: duplicate ids")
    for claim in paper.claims:
        if claim.quantity not in QUANTITIES:
            raise SwarmtaiError(
                f"{path.name}: {claim.id} has quantity {claim.quantity!r} (known: "
                f"{', '.join(QUANTITIES)})"
            )
        if claim.kind not in KIND_FIELDS:
            raise SwarmtaiError(f"{path.name}: {claim.id} has unknown kind {claim.kind!r}")
        lacking = [f for f in KIND_FIELDS[claim.kind] if getattr(claim, f) in (None, ())]
        pairs = claim.kind not in ("below", "share_of_runs")
        if lacking or len(claim.methods) != (2 if pairs else 1):
            raise SwarmtaiError(
                f"{path.name}: {claim.id} ({claim.kind}) needs {2 if pairs else 1} methods"
                + (f" and {', '.join(lacking)}" if lacking else "")
            )
    for claim in paper.claims:
        if claim.paper_model is not None:
            _check_model(claim, path.name)
    measures = [v.measure for v in paper.values]
    measures += [c.measure for t in paper.tables for c in t.columns]
    unknown = sorted(set(measures) - set(MEASURES))
    if unknown:
        raise SwarmtaiError(f"{path.name}: unknown measures {', '.join(unknown)}")
    return paper


def _check_model(claim: PaperClaim, where: str) -> None:
    """A paper model names exactly the claim's methods, each a list of [weight, mean, sd]."""
    model = claim.paper_model or {}
    ok = isinstance(model, dict) and set(model) == set(claim.methods) and bool(claim.model_source)
    for parts in model.values() if ok else ():
        ok = ok and isinstance(parts, list) and len(parts) > 0
        for part in parts if ok else ():
            numbers = isinstance(part, list) and len(part) == 3
            ok = numbers and all(isinstance(v, (int, float)) for v in part)
            ok = ok and part[0] > 0 and part[2] >= 0
    if not ok:
        raise SwarmtaiError(
            f"{where}: {claim.id}'s paper_model must give each of {', '.join(claim.methods)} "
            "a list of [weight > 0, mean, sd >= 0], with a model_source"
        )


def paper_levels(task: str) -> list[float]:
    """The fitness levels of the paper's complexity table for ``task`` (Table 2: 0.60-0.85 for
    aggregation, Table 3: 0.2-0.9 for sharing), as ``paper.toml`` holds them."""
    tables = [t for t in load_paper().tables if t.task == task and t.key == "fitness level"]
    if not tables:
        raise SwarmtaiError(f"paper.toml has no complexity table for {task}")
    return [float(row[0]) for row in tables[0].rows]
