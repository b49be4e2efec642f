# SPDX-License-Identifier: Apache-2.0
"""compute() in threads: correct results side by side, and the GIL released while it works."""
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import opencv_dt
from conftest import pair_by_scene, read_pair

SCENES = ["venus", "tsukuba", "teddy", "cones"]


def compute(scene, matcher=None):
    pair = pair_by_scene(scene)
    left, right = read_pair(pair)
    matcher = matcher or opencv_dt.StereoDTMatcher_create(pair["ndisp_suggested"])
    return matcher.compute(left, right)


def test_matchers_in_threads_give_the_results_of_one_thread():
    expected = {scene: compute(scene) for scene in SCENES}
    with ThreadPoolExecutor(len(SCENES)) as pool:
        # Each scene three times, all at once, each call with its own matcher.
        results = list(pool.map(lambda s: (s, compute(s)), SCENES * 3))
    for scene, disparity in results:
        assert np.array_equal(disparity, expected[scene]), scene


def test_one_matcher_shared_by_threads_gives_correct_results():
    # Calls on one matcher wait for each other (its buffers are per matcher).
    matcher = opencv_dt.StereoDTMatcher_create(60)
    expected = {scene: compute(scene, matcher) for scene in ("teddy", "cones")}
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda s: (s, compute(s, matcher)), ["teddy", "cones"] * 4))
    for scene, disparity in results:
        assert np.array_equal(disparity, expected[scene]), scene


def test_compute_releases_the_gil():
    """While a worker thread is inside compute(), the main thread executes Python bytecode.

    The worker reads `ticks` just before and just after compute(); only the main thread
    increments it. The switch interval is set far above compute()'s duration, so nothing forces
    the worker to hand the GIL over between its two reads: if compute() kept the GIL, the main
    thread could not run in between and the two reads would be equal, on any machine.
    """
    pair = pair_by_scene("000046_10")
    left, right = read_pair(pair)
    matcher = opencv_dt.StereoDTMatcher_create(pair["ndisp_suggested"])
    matcher.compute(left, right)  # warm-up: the OpenCL programs are built
    ticks = [0]
    seen = {}
    started = threading.Event()

    def worker():
        started.set()
        seen["before"] = ticks[0]
        seen["disparity"] = matcher.compute(left, right)
        seen["after"] = ticks[0]

    interval = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        thread = threading.Thread(target=worker)
        thread.start()
        started.wait()
        # Bounded: once it has counted, the main thread blocks in join() and lets the worker on.
        while thread.is_alive() and ticks[0] < 100000:
            ticks[0] += 1
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert seen["after"] > seen["before"], "the main thread ran no Python code during compute()"
    assert np.array_equal(seen["disparity"], matcher.compute(left, right))
