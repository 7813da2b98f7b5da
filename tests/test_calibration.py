"""`bench random-population`'s table (swarmtai.calibration), by hand: it names the task by its
registered label and preset, and shows survivors only where robots can die."""

from __future__ import annotations

from swarmtai.calibration import format_random_population


def _result(task: str, preset: str) -> dict:
    row = {"seed": 0, "best_fitness": 0.5, "mean_fitness": 0.25, "survivor_share": 0.125}
    return {
        "task": task,
        "fit_preset": preset,
        "genomes": 20,
        "trials": 2,
        "overrides": [],
        "seeds": [row],
        "best_fitness": 0.5,
        "survivor_share": 0.125,
    }


def test_the_table_names_the_task_by_its_label() -> None:
    lines = format_random_population(_result("sharing", "sharing-fit")).splitlines()
    assert (
        lines[0]
        == "random initial populations, resource sharing (sharing-fit): 20 genomes x 2 trials"
    )
    assert lines[2].split() == ["0", "0.500", "0.250", "12.5%"]


def test_without_the_energy_model_no_survivor_share_is_shown() -> None:
    lines = format_random_population(_result("aggregation", "aggregation-fit")).splitlines()
    assert lines[0].startswith("random initial populations, aggregation (aggregation-fit):")
    assert lines[2].split() == ["0", "0.500", "0.250", "-"]
