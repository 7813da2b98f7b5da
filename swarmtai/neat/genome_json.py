"""Genome files: the ``swarmtai-genome/2`` JSON format (README, "Genome files").

``{"format": "swarmtai-genome/2", "inputs": n, "outputs": 3, "nodes": [...], "connections": [...]}``

Version 2 adds a ``"steepness"`` number to every non-input node (the factor k of
``act(k * net)``; evolvable on outputs). Version 1 files, written before steepness existed,
still load, with steepness 1.0 on every node, which is exactly how they were simulated.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from swarmtai.errors import GenomeError
from swarmtai.fileio import read_input_bytes, read_input_text, write_atomic, write_text_atomic
from swarmtai.neat.genome import ConnectionGene, Genome, NodeGene, make_genome

FORMAT = "swarmtai-genome/2"
FORMAT_V1 = "swarmtai-genome/1"


def genome_to_dict(genome: Genome) -> dict[str, Any]:
    """The JSON-ready form of a genome."""
    nodes: list[dict[str, Any]] = []
    for n in genome.nodes:
        if n.kind == "input":
            nodes.append({"id": n.id, "kind": "input"})
        else:
            nodes.append(
                {
                    "id": n.id,
                    "kind": n.kind,
                    "bias": n.bias,
                    "activation": n.activation,
                    "steepness": n.steepness,
                }
            )
    connections = [
        {
            "innovation": c.innovation,
            "src": c.src,
            "dst": c.dst,
            "weight": c.weight,
            "enabled": c.enabled,
        }
        for c in genome.connections
    ]
    return {
        "format": FORMAT,
        "inputs": genome.n_inputs,
        "outputs": genome.n_outputs,
        "nodes": nodes,
        "connections": connections,
    }


MAX_ID = 2**31 - 1
"""Node ids, innovation numbers and node counts fit the kernels' int32 indices."""


def _field(obj: dict[str, Any], key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if key not in obj:
        raise GenomeError(f"{where}: missing field '{key}'")
    value = obj[key]
    # bool is an int in Python: reject it where a number is expected, and vice versa.
    if isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
        raise GenomeError(f"{where}: field '{key}' has the wrong type ({type(value).__name__})")
    if kind is int and isinstance(value, int) and not 0 <= value <= MAX_ID:
        raise GenomeError(f"{where}: field '{key}' must lie in 0..{MAX_ID}")
    if isinstance(value, int) and kind is not int and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            raise GenomeError(f"{where}: field '{key}' is too large") from None
    return value


def _check_keys(obj: Any, allowed: set[str], where: str) -> None:
    if not isinstance(obj, dict):
        raise GenomeError(f"{where}: expected a JSON object")
    unknown = sorted(set(obj) - allowed)
    if unknown:
        raise GenomeError(f"{where}: unknown field '{unknown[0]}'")


MAX_STEEPNESS = 1000.0
"""The largest output steepness a genome file may give (an evolved one stays within a few
units: NEAT4J perturbs it by U(-0.5, 0.5) at the mutation rate); beyond, float32 overflows."""


def genome_from_dict(obj: Any) -> Genome:
    """Parse and validate a genome dictionary; raise :class:`GenomeError` on any problem."""
    _check_keys(obj, {"format", "inputs", "outputs", "nodes", "connections"}, "genome")
    version = obj.get("format")
    if version not in (FORMAT, FORMAT_V1):
        raise GenomeError(
            f"genome: format must be '{FORMAT}' (or '{FORMAT_V1}'), got {obj.get('format')!r}"
        )
    node_keys = {"id", "kind", "bias", "activation"}
    if version == FORMAT:
        node_keys.add("steepness")
    n_inputs = _field(obj, "inputs", int, "genome")
    n_outputs = _field(obj, "outputs", int, "genome")
    nodes: list[NodeGene] = []
    for i, raw in enumerate(_field(obj, "nodes", list, "genome")):
        where = f"nodes[{i}]"
        _check_keys(raw, node_keys, where)
        kind = _field(raw, "kind", str, where)
        node_id = _field(raw, "id", int, where)
        if kind == "input":
            _check_keys(
                raw, {"id", "kind"}, f"{where} (an input node: no bias, activation or steepness)"
            )
            nodes.append(NodeGene(node_id, "input"))
        elif kind in ("output", "hidden"):
            bias = float(_field(raw, "bias", (int, float), where))
            activation = _field(raw, "activation", str, where)
            steepness = 1.0
            if version == FORMAT:
                steepness = float(_field(raw, "steepness", (int, float), where))
                if not abs(steepness) <= MAX_STEEPNESS:
                    raise GenomeError(
                        f"{where}: steepness {steepness!r} is not a number within "
                        f"+-{MAX_STEEPNESS:g}"
                    )
            nodes.append(NodeGene(node_id, kind, bias, activation, steepness))
        else:
            raise GenomeError(f"{where}: unknown kind '{kind}'")
    connections: list[ConnectionGene] = []
    for i, raw in enumerate(_field(obj, "connections", list, "genome")):
        where = f"connections[{i}]"
        _check_keys(raw, {"innovation", "src", "dst", "weight", "enabled"}, where)
        connections.append(
            ConnectionGene(
                _field(raw, "innovation", int, where),
                _field(raw, "src", int, where),
                _field(raw, "dst", int, where),
                float(_field(raw, "weight", (int, float), where)),
                _field(raw, "enabled", bool, where),
            )
        )
    return make_genome(n_inputs, n_outputs, nodes, connections)


def load_genome(path: str | os.PathLike[str]) -> Genome:
    """Read a genome file; any problem (missing file, bad JSON, invalid genome) is a GenomeError."""
    path = Path(path)
    text = read_input_text(path, "genome file", GenomeError)
    obj = _parse_json(text, path)
    try:
        return genome_from_dict(obj)
    except GenomeError as exc:
        raise GenomeError(f"{path}: {exc}") from exc


def _parse_json(text: str, path: Path) -> Any:
    """JSON of a genome or population file; bad JSON, NaN/Infinity or deep nesting is a
    GenomeError naming the file."""
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ValueError) as exc:
        raise GenomeError(f"{path}: not valid JSON ({exc})") from exc
    except RecursionError:
        raise GenomeError(f"{path}: JSON nested too deeply") from None


def _reject_constant(name: str) -> float:
    raise ValueError(f"non-finite number {name}")


def save_genome(path: str | os.PathLike[str], genome: Genome) -> None:
    """Write a genome file atomically (a temporary file renamed over the target)."""
    write_text_atomic(Path(path), json.dumps(genome_to_dict(genome), indent=1) + "\n")


POPULATION_FORMAT = "swarmtai-population/1"
"""A list of genomes in one file: ``{"format", "source", "genomes": [genome, ...]}``, plain or
gzip-compressed JSON (a name ending in ``.gz``); the benchmarks' evolved populations."""


def population_to_dict(genomes: list[Genome], source: str) -> dict[str, Any]:
    """A population file's content; ``source`` says where the genomes come from."""
    return {
        "format": POPULATION_FORMAT,
        "source": source,
        "genomes": [genome_to_dict(g) for g in genomes],
    }


def save_population(path: str | os.PathLike[str], genomes: list[Genome], source: str) -> None:
    """Write a population file atomically, gzip-compressed when the name ends in ``.gz``."""
    import gzip

    path = Path(path)
    text = json.dumps(population_to_dict(genomes, source), separators=(",", ":")) + "\n"
    data = text.encode("utf-8")
    if path.suffix == ".gz":
        data = gzip.compress(data, mtime=0)  # the same bytes for the same genomes
    write_atomic(path, lambda fh: fh.write(data))


def load_population(path: str | os.PathLike[str]) -> list[Genome]:
    """Read a population file (see POPULATION_FORMAT); any problem is a GenomeError."""
    import zlib

    from swarmtai.fileio import MAX_INPUT_BYTES

    path = Path(path)
    if path.suffix == ".gz":
        raw = read_input_bytes(path, "population file", GenomeError)
        unpack = zlib.decompressobj(wbits=31)  # gzip; at most MAX_INPUT_BYTES unpacked
        try:
            data = unpack.decompress(raw, MAX_INPUT_BYTES)
            if unpack.unconsumed_tail:
                raise GenomeError(f"{path}: unpacks to more than {MAX_INPUT_BYTES // 2**20} MiB")
            text = data.decode("utf-8")
        except (zlib.error, UnicodeDecodeError) as exc:
            raise GenomeError(f"{path}: not a gzip-compressed UTF-8 file ({exc})") from None
    else:
        text = read_input_text(path, "population file", GenomeError)
    obj = _parse_json(text, path)
    if not isinstance(obj, dict) or obj.get("format") != POPULATION_FORMAT:
        raise GenomeError(f"{path}: not a {POPULATION_FORMAT} file")
    return genomes_from_list(obj.get("genomes"), str(path))


def genomes_from_list(genomes: Any, where: str) -> list[Genome]:
    """Parse a non-empty list of genome dictionaries of one shape (the same inputs and
    outputs), as a population file or a checkpoint holds them; any problem is a GenomeError
    that names ``where``."""
    if not isinstance(genomes, list) or not genomes:
        raise GenomeError(f"{where}: 'genomes' must be a non-empty list")
    out = []
    for i, g in enumerate(genomes):
        try:
            out.append(genome_from_dict(g))
        except GenomeError as exc:
            raise GenomeError(f"{where}: genome {i}: {exc}") from exc
    if len({(g.n_inputs, g.n_outputs) for g in out}) != 1:
        raise GenomeError(f"{where}: the genomes have different inputs or outputs")
    return out
