"""The sweep's live progress line (swarmtai.progress), by hand."""

from __future__ import annotations

from swarmtai.progress import SweepProgress, duration


def test_duration() -> None:
    assert duration(0) == "0m00s"
    assert duration(247.4) == "4m07s"
    assert duration(3900) == "1h05m"
    assert duration(-3) == "0m00s"


def test_progress_line_counts_runs_and_projects_the_rest() -> None:
    p = SweepProgress.start([("a-s0", 10), ("a-s1", 10), ("b-s0", 10), ("b-s1", 10)], now=100.0)
    assert p.line(100.0) == "sweep 0m00s: 0 done, 0 running, 4 left | ETA -"
    p.finish("b-s1", 9, 0.5)  # complete before the sweep began: it computed nothing here
    p.report("a-s0", 3, 0.25)  # first report: generations 3.. are this sweep's
    p.report("a-s0", 4, 0.3, timed=(20.0, 1))  # generation 4 took 20 s (3 held the compiling)
    p.report("a-s1", 0, None)
    p.report("a-s0", 2, 0.1)  # a late, older report changes nothing
    # 20 s a generation, whatever the clock says; left: 5 + 9 + 10 = 24, one at a time -> 480 s
    assert p.line(160.0) == (
        "sweep 1m00s: 1 done, 2 running, 1 left | a-s0 gen 4/9 best 0.3000 | "
        "a-s1 gen 0/9 best - | ETA 8m00s"
    )
    p.finish("a-s0", 9, 0.6)
    assert p.running[0].name == "a-s1"
    assert p.line(160.0).startswith("sweep 1m00s: 2 done, 1 running, 1 left | a-s1 gen 0/9")


def test_a_sweep_with_nothing_left_has_no_eta_to_wait_for() -> None:
    p = SweepProgress.start([("a-s0", 3)], now=0.0)
    p.finish("a-s0", 2, 0.4)  # complete already
    assert p.eta(5.0) == 0.0
    assert p.line(5.0) == "sweep 0m05s: 1 done, 0 running, 0 left | ETA 0m00s"


def test_a_restarted_sweep_starts_its_eta_from_the_stored_times() -> None:
    # 2 runs of 10 generations, one stopped after generation 5; stored: 3 s a generation
    p = SweepProgress.start([("a-s0", 10), ("a-s1", 10)], 0.0, seconds_per_generation=3.0, slots=2)
    p.report("a-s0", 5, 0.2, first=6)  # nothing computed yet by this sweep
    # left: 4 + 10 = 14 generations, 2 at a time, 3 s each -> 21 s, whatever the clock says
    assert p.eta(100.0) == 14 * 3.0 / 2
    p.report("a-s0", 9, 0.3, timed=(40.0, 3))  # done: 3 timed generations, 40 s
    p.report("a-s1", 5, 0.1, first=0, timed=(50.0, 5))
    # 8 timed, fewer than WARMUP (5) per slot: still the stored 3 s; one run left, alone
    assert p.eta(1000.0) == 4 * 3.0 / 1
    p.report("a-s1", 7, 0.1, timed=(70.0, 7))
    # 10 timed generations, 110 s, averaged with the stored 3 s counted as 10 generations
    assert p.eta(1000.0) == 2 * (110.0 + 30.0) / 20


def test_without_stored_times_the_eta_waits_for_a_timed_generation() -> None:
    p = SweepProgress.start([("a-s0", 10)], 0.0, slots=2)
    assert p.eta(30.0) is None
    p.report("a-s0", 0, 0.1)  # generation 0 holds the compiling: not timed
    assert p.eta(30.0) is None
    p.report("a-s0", 1, 0.1, timed=(4.0, 1))
    assert p.eta(30.0) == 8 * 4.0  # one run: one slot busy


def test_the_board_leaves_each_runs_first_generation_untimed() -> None:
    from swarmtai.sweep import ProgressBoard

    board = ProgressBoard()
    board.report("a-s0", 6, 0.2, 30.0)  # the first generation of this sweep: compiling
    board.report("a-s0", 7, 0.3, 4.0)
    board.report("a-s0", 8, 0.3, 5.0)
    assert board.snapshot() == {"a-s0": (6, 8, 0.3, (9.0, 2))}


def test_runs_not_started_add_their_start_up() -> None:
    p = SweepProgress.start([("a-s0", 10), ("a-s1", 10)], 0.0, seconds_per_generation=2.0,
                            slots=1, startup=8.0)  # fmt: skip
    assert p.eta(0.0) == 20 * 2.0 + 2 * 8.0
    p.report("a-s0", 0, 0.1)  # a-s0 has started: only a-s1's start-up is left
    assert p.eta(0.0) == 19 * 2.0 + 8.0
