"""Bad input and faults, by subject: every case one ``error:`` line with exit code 2 and the
user's files byte-identical (``test_safety``: the data-loss cases, the lock, validate-then-act;
``test_last_mile`` and ``test_fuzz_findings``: the corpora's findings; ``test_never_a_traceback``:
the property over generated inputs; ``test_full_disk``: a disk that fills mid-run)."""
