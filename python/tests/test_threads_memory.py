"""Solves release the GIL, so threads solve at once; many solves keep memory bounded."""

import threading

import numpy as np

import flinq


def test_a_solve_lets_other_threads_run(assert_lets_other_threads_run):
    spec = flinq.bundled("two_unicycles").to_dict()
    spec["horizon"] = 2000  # a solve of a second or so
    game = flinq.Game(spec)
    assert_lets_other_threads_run(
        lambda: flinq.solve(game, solver="baseline", max_iterations=20))


def test_two_threads_solve_at_once_and_get_the_sequential_results():
    games = [flinq.bundled("intersection"), flinq.bundled("overtaking")]
    sequential = [flinq.solve(g, solver="flat") for g in games]
    barrier = threading.Barrier(2)
    parallel = [None, None]

    def run(i):
        barrier.wait()
        parallel[i] = flinq.solve(games[i], solver="flat")

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, p in zip(sequential, parallel, strict=True):
        np.testing.assert_array_equal(p.states, s.states)
        np.testing.assert_array_equal(p.feedback_gains, s.feedback_gains)


def resident_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * 4096


def test_a_thousand_solves_keep_memory_bounded():
    game = flinq.bundled("two_unicycles")
    x0 = game.initial_state.copy()
    for _ in range(100):  # allocator pools and caches settle
        flinq.solve(game, solver="flat", x0=x0, max_iterations=3)
    before = resident_bytes()
    for i in range(900):
        x0[0] = 1e-3 * i
        result = flinq.solve(game, solver="flat", x0=x0, max_iterations=3)
        flinq.certify(result, max_iterations=1)
    growth = resident_bytes() - before
    # One result holds ≈ 30 kB of arrays: a leak of each would grow ≈ 27 MB.
    assert growth < 8 * 2**20, f"resident memory grew {growth / 2**20:.1f} MiB"
