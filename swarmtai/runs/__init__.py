"""The run directory (docs/evolution.md; the layout in :mod:`swarmtai.runs.layout`), one module
a concept, and its names as they were first imported, ``from swarmtai.runs import load_run``:

- :mod:`~swarmtai.runs.layout` -- the files, their names and the ``.npz`` files;
- :mod:`~swarmtai.runs.packed` -- the packed layout, and unpacking it;
- :mod:`~swarmtai.runs.checkpoint` -- what a run needs to go on;
- :mod:`~swarmtai.runs.read` -- the read-back for analysis (``Run``, ``load_run``);
- :mod:`~swarmtai.runs.safety` -- the marker, what a run owns, the lock;
- :mod:`~swarmtai.runs.writer` -- one generation's files in the crash-safe order;
- :mod:`~swarmtai.runs.lifecycle` -- a new or resumed run, and what a resume checks;
- :mod:`~swarmtai.runs.compact` -- packing run directories.
"""

from swarmtai.fileio import check_out_path
from swarmtai.runs.checkpoint import CHECKPOINT_FIELDS, Checkpoint, read_checkpoint
from swarmtai.runs.layout import (
    ARCHIVE,
    CHECKPOINT,
    CHECKPOINT_FORMAT,
    CHECKPOINT_FORMAT_1,
    CONFIG,
    GENERATION_FILE,
    GENERATIONS,
    LOCK,
    MARKER,
    RECORDING,
    RUN_FORMAT,
    best_path,
    population_path,
    read_npz,
    run_dir_name,
    write_npz,
)
from swarmtai.runs.lifecycle import (
    OpenRun,
    discard_after,
    locked,
    new_run,
    resumed_run,
    validate_resume,
)
from swarmtai.runs.read import Run, load_run, read_config_file, read_records
from swarmtai.runs.safety import (
    RunInUseError,
    RunLock,
    abandon_new_run,
    config_digest,
    is_run_dir,
    only_ours,
    prepare_new_run,
    remove_run_files,
    require_run_dir,
    write_run_config,
)
from swarmtai.runs.writer import FAULT_ENV, RunWriter

__all__ = [
    "ARCHIVE",
    "CHECKPOINT",
    "CHECKPOINT_FIELDS",
    "CHECKPOINT_FORMAT",
    "CHECKPOINT_FORMAT_1",
    "CONFIG",
    "FAULT_ENV",
    "GENERATIONS",
    "GENERATION_FILE",
    "LOCK",
    "MARKER",
    "RECORDING",
    "RUN_FORMAT",
    "Checkpoint",
    "OpenRun",
    "Run",
    "RunInUseError",
    "RunLock",
    "RunWriter",
    "abandon_new_run",
    "best_path",
    "check_out_path",
    "config_digest",
    "discard_after",
    "is_run_dir",
    "load_run",
    "locked",
    "new_run",
    "only_ours",
    "population_path",
    "prepare_new_run",
    "read_checkpoint",
    "read_config_file",
    "read_npz",
    "read_records",
    "remove_run_files",
    "require_run_dir",
    "resumed_run",
    "run_dir_name",
    "validate_resume",
    "write_npz",
    "write_run_config",
]
