"""The search strategies' golden runs: small runs of every scoring mode, and the SHA-256 of each
of their files, so that a change to how the modes are dispatched can be shown to leave every
number of every run unchanged (tests/search/test_golden.py).

The digests in ``golden.json`` were written by the code before the strategy registry
(commit 3214526) with ``python -m tests.search.golden``; they are never rewritten by a test.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

GOLDEN = Path(__file__).with_name("golden.json")

SIZE = [
    "--generations",
    "4",
    "--population",
    "16",
    "--set",
    "sim.steps=400",
    "--set",
    "sim.energy_max=160.0",
    "--set",
    "log.rerun=false",
    "--quiet",
]
"""Big enough that fitness varies within a population (robots find the station in 400 steps),
small enough for seconds."""

CASES: dict[str, list[str]] = {
    "fitness": ["--preset", "tiny-sharing", "--set", "search.mode=fitness"],
    "random": ["--preset", "tiny-sharing", "--set", "search.mode=random"],
    "novelty": ["--preset", "tiny-sharing", "--set", "search.mode=novelty"],
    "novelty-scaled": [
        "--preset",
        "tiny-sharing",
        "--set",
        "search.mode=novelty",
        "--set",
        "search.behaviour=extra",
        "--set",
        "search.behaviour_scaling=archive-spread",
    ],
    "pmcns": ["--preset", "tiny-sharing"],
    "scalarization": ["--preset", "tiny-sharing", "--set", "search.mode=scalarization"],
    "scalarization-linear": [
        "--preset",
        "tiny-sharing",
        "--set",
        "search.mode=scalarization",
        "--set",
        "search.rho_schedule=linear",
    ],
    "scalarization-adaptive": [
        "--preset",
        "tiny-sharing",
        "--set",
        "search.mode=scalarization",
        "--set",
        "search.rho_schedule=adaptive",
        "--set",
        "search.rho_patience=1",
        "--set",
        "search.rho_step=0.1",
    ],
    "aggregation-novelty": ["--preset", "smoke-aggregation", "--seed", "1"],
}


def run_case(name: str, out: Path) -> None:
    """Run the golden case ``name`` into ``out`` through the CLI."""
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", "evolve", *CASES[name], *SIZE, "--out", str(out)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise RuntimeError(f"golden case {name} failed: {done.stderr}")


def digests(run_dir: Path) -> dict[str, str]:
    """SHA-256 of every file of a run; generations.jsonl without its timings; the lock (a PID)
    left out."""
    out = {}
    for path in sorted(run_dir.rglob("*")):
        if not path.is_file() or path.name == ".swarmtai.lock":
            continue
        data = path.read_bytes()
        if path.name == "generations.jsonl":
            records = [json.loads(line) for line in data.decode().splitlines()]
            for record in records:
                record.pop("seconds")
            data = json.dumps(records).encode()
        out[str(path.relative_to(run_dir))] = hashlib.sha256(data).hexdigest()
    return out


def main() -> None:
    import tempfile

    golden = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in CASES:
            out = Path(tmp) / name
            run_case(name, out)
            golden[name] = digests(out)
            print(name, len(golden[name]), "files")
    GOLDEN.write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
