"""The collector pause of the library calls, and the embedding caller's switch for it."""

from __future__ import annotations

import gc
import threading

from kb.gcpause import collector_paused, collector_pausing


def test_pausing_switched_off_keeps_the_collector_running_in_that_thread_only() -> None:
    seen: list[tuple[str, bool]] = []

    def other_thread() -> None:
        with collector_paused():
            seen.append(("other thread", gc.isenabled()))

    with collector_pausing(False):
        worker = threading.Thread(target=other_thread)
        worker.start()
        worker.join()
        with collector_paused():
            seen.append(("caller", gc.isenabled()))
    with collector_paused():
        seen.append(("after the block", gc.isenabled()))
    assert seen == [("other thread", False), ("caller", True), ("after the block", False)]
    assert gc.isenabled()
