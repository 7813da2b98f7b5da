"""swarmtai.interrupt: a Ctrl-C inside a deferred block arrives when the block ends, at the
handler that was in place before it, and nothing changes when no signal comes."""

from __future__ import annotations

import signal
import threading
import traceback

import pytest

from swarmtai.interrupt import deferred_interrupt


def interrupted_block(done: list[str]) -> None:
    with deferred_interrupt():
        signal.raise_signal(signal.SIGINT)
        done.append("after the signal")


def nested_blocks(done: list[str]) -> None:
    with deferred_interrupt():
        with deferred_interrupt():
            signal.raise_signal(signal.SIGINT)
        done.append("between the blocks")  # the inner block handed it to the outer one


def test_the_block_finishes_then_the_interrupt_arrives() -> None:
    done: list[str] = []
    with pytest.raises(KeyboardInterrupt) as info:
        interrupted_block(done)
    assert done == ["after the signal"]
    assert traceback.extract_tb(info.tb)[-1].filename.endswith("swarmtai/interrupt.py")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_no_signal_no_interrupt() -> None:
    with deferred_interrupt():
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_nested_blocks_deliver_once_when_the_outer_one_ends() -> None:
    done: list[str] = []
    with pytest.raises(KeyboardInterrupt):
        nested_blocks(done)
    assert done == ["between the blocks"]


def test_a_handler_of_the_callers_gets_the_signal() -> None:
    seen: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    try:
        with deferred_interrupt():
            signal.raise_signal(signal.SIGINT)
            assert seen == []
        assert seen == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, previous)


def test_an_ignored_signal_stays_ignored() -> None:
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with deferred_interrupt():
            signal.raise_signal(signal.SIGINT)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


def test_outside_the_main_thread_it_changes_nothing() -> None:
    handlers = []

    def work() -> None:
        with deferred_interrupt():
            handlers.append(signal.getsignal(signal.SIGINT))

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert handlers == [signal.default_int_handler]
