"""DesignStudy on Dask and in this process: the same numbers, a killed worker, resuming (issue 15).

One LocalCluster of 2 worker processes serves the module; it is closed at the end and no
child process is left behind.
"""
import math
import multiprocessing
import os
import signal

import pytest

import redkin
from redkin.analysis import Box, DesignStudy, Points, ResultStore, grid, path_points

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       env={"NUMBA_NUM_THREADS": "1"})
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()
        assert not multiprocessing.active_children()          # no worker or nanny left running


CANDS = grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.2, 0.2), (0.3, 0.4, 0.1)], limits="lwa")
BOX = Box((0.1, -0.4, 0.0), (0.7, 0.4, 0.8))


def study(**kw):
    return DesignStudy(BOX, CANDS, 0.05, **{"chunk_size": 300, **kw})          # 12 x 16 x 16 = 3072 targets


@pytest.fixture(scope="module")
def reference():
    return DesignStudy(BOX, CANDS, 0.05, chunk_size=1 << 24).run(client="process")   # one chunk per candidate


def test_distributed_equals_single_process_exactly(client, reference):
    s = study()
    assert len(s.chunks()) == 11
    got = s.run(client=client)
    assert got == s.run(client="process") == reference
    rows = got.table()
    assert [r["name"] for r in rows] == [a.name for a in CANDS]
    assert all(r["targets"] == 3072 for r in rows)
    assert len({r["mean_measure"] for r in rows}) == 3                 # the candidates do differ


MIXED = grid([0.3], [(0.3, 0.3, 0.2), (0.3, 0.25, 0.15, 0.1), (0.3, 0.2, 0.15, 0.1, 0.1)], limits="lwa")


def test_a_mixed_study_of_3_4_and_5_links_distributed_equals_single_process(client):
    s = DesignStudy(BOX, MIXED, 0.1, chunk_size=50, phi_samples=8)             # 384 targets, 8 chunks each
    got = s.run(client=client)
    assert got == s.run(client="process")
    assert [r["n_links"] for r in got.table()] == [3, 4, 5] and got.mixed and got.rank_column == "mean_share"
    assert got.units()["mean_measure"] == "rad^(n-2)" and got.units()["mean_share"] == "share"
    assert [len(r) for r in got.table()] == [len(got.header)] * 3 and math.isnan(got.table()[0]["l6"])
    with pytest.raises(ValueError, match="not comparable; use mean_share"):
        got.pareto(("reachable", "mean_measure"))
    with pytest.raises(ValueError, match="not comparable"):
        got.table(sort="min_measure")
    assert got.pareto() == got.pareto(("reachable", "mean_share"))
    assert got.table(sort="rank") == got.table(sort="mean_share")


def test_store_keys_include_the_link_count_and_a_mixed_study_resumes(tmp_path):
    s = DesignStudy(BOX, MIXED[:2], 0.2, phi_samples=6)
    specs = [s.spec(a) for a in MIXED[:2]]
    assert [sp["links"] for sp in specs] == [3, 4] and specs[1]["phi_samples"] == 6
    assert s.key(MIXED[0]) != s.key(MIXED[1])
    assert DesignStudy(BOX, MIXED[:2], 0.2, phi_samples=7).key(MIXED[1]) != s.key(MIXED[1])   # the grid: a new key
    assert DesignStudy(BOX, MIXED[:2], 0.2, phi_samples=7).key(MIXED[0]) == s.key(MIXED[0])   # not for n = 3
    store = ResultStore(tmp_path / "store")
    first = s.run(client="process", store=store)
    calls = []
    assert s.run(client="process", store=store, progress=lambda *a: calls.append(a)) == first
    assert len(calls) == 2 and len(store.keys()) == 2                          # both read back
    alone = DesignStudy(BOX, MIXED[:1], 0.2)                                    # the 3-link row, reused alone
    assert alone.run(client="process", store=store) == alone.run(client="process")


def test_point_regions_ship_their_slices_and_agree(client):
    s = DesignStudy(path_points(redkin.paths.eq44(), 0.01), CANDS, chunk_size=37)
    got = s.run(client=client)
    assert got == s.run(client="process")
    assert got.table()[0]["targets"] == 301 and math.isnan(got.table()[0]["dead_volume"])


def test_a_worker_killed_mid_study_still_gives_the_same_result(client, reference):
    s = study(chunk_size=100)                                      # 31 tasks per candidate
    pids = client.run(os.getpid)
    killed = []

    def progress(i, n, finished):
        if not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)                        # the nanny restarts it; the tasks are rerun
            killed.append(victim)
    got = s.run(client=client, progress=progress)
    assert killed and got == reference
    client.wait_for_workers(2, timeout=300)                        # a liveness bound: the restart imports redkin (slow under load)
    assert killed[0] not in client.run(os.getpid).values()         # that worker process did die


class Stop(Exception):
    pass


def test_an_interrupted_run_is_resumed_and_the_rerun_skips_what_was_written(tmp_path, reference):
    s = study()
    store = ResultStore(tmp_path / "store")
    calls = []

    def stop_after_first(i, n, finished):
        calls.append((i, n, finished))
        if finished:
            raise Stop
    with pytest.raises(Stop):
        s.run(client="process", store=store, progress=stop_after_first)
    assert len(store.keys()) == 1 == sum(f for _, _, f in calls)
    first = store.folder / f"{store.keys()[0]}.json"
    stamp = first.stat().st_mtime_ns
    calls.clear()
    got = s.run(client="process", store=store, progress=lambda i, n, f: calls.append((i, n, f)))
    assert got == reference
    assert calls[0] == (0, 3072, True)                             # candidate 0 read back whole: not evaluated
    assert sum(1 for i, _, _ in calls if i == 0) == 1
    assert sum(1 for i, _, _ in calls if i == 1) == len(s.chunks())
    assert first.stat().st_mtime_ns == stamp and len(store.keys()) == 3
    calls.clear()
    assert s.run(client="process", store=store, progress=lambda *a: calls.append(a)) == reference
    assert len(calls) == 3                                         # everything skipped
    changed = DesignStudy(BOX, CANDS[:1], 0.05, dead_below=0.5)    # another threshold: not reused
    calls.clear()
    changed.run(client="process", store=store, progress=lambda *a: calls.append(a))
    assert len(calls) == 1 and len(store.keys()) == 4


def test_without_dask_the_default_runs_in_this_process(monkeypatch, reference):
    monkeypatch.setitem(__import__("sys").modules, "dask.distributed", None)     # import fails: as if absent
    assert not redkin.analysis.dask_available()
    assert study().run() == reference


def test_the_default_local_cluster(client, reference):
    before = set(multiprocessing.active_children())                  # the module's cluster
    assert study(chunk_size=1000).run(n_workers=1) == reference
    assert set(multiprocessing.active_children()) <= before            # its own cluster is gone


def test_bad_studies_are_refused():
    with pytest.raises(ValueError, match="resolution"):
        DesignStudy(BOX, CANDS)
    with pytest.raises(ValueError, match="candidates"):
        DesignStudy(BOX, [], 0.1)
    with pytest.raises(ValueError, match="chunk_size"):
        DesignStudy(BOX, CANDS, 0.1, chunk_size=0)
    with pytest.raises(TypeError, match="candidates\\[0\\]"):
        DesignStudy(BOX, ["arm"], 0.1)
    with pytest.raises(TypeError, match="region"):
        DesignStudy([[0, 0, 0]], CANDS, 0.1)
    with pytest.raises(ValueError, match="client"):
        study().run(client="cluster")
    with pytest.raises(ValueError, match="dead_below"):
        DesignStudy(Points([[0.4, 0, 0.3]]), CANDS, dead_below=-1)
    with pytest.raises(ValueError, match="phi_samples"):
        DesignStudy(BOX, MIXED, 0.1, phi_samples=0)
    with pytest.raises(ValueError, match="2\\^20 grid points"):
        DesignStudy(BOX, MIXED, 0.1, phi_samples=200)


def test_one_link_count_other_than_3_ranks_by_its_measure_in_its_unit():
    got = DesignStudy(BOX, MIXED[1:2], 0.2, phi_samples=6).run(client="process")
    assert not got.mixed and got.rank_column == "mean_measure" and got.units()["min_measure"] == "rad^2"
    r = got.table()[0]
    assert r["mean_share"] == r["mean_measure"] / (2 * math.pi) ** 2 and 0 < r["mean_share"] < 1


# -- hostile studies (issue 21, audit new-surfaces S1-S4) ---------------------------------------------------------

def test_work_is_estimated_and_bounded_before_any_work():
    """S1: targets x candidates in core-hours (the measured per-target costs), refused over the bound."""
    from redkin.analysis.study import MAX_CORE_HOURS, SECONDS_PER_TARGET
    big = DesignStudy(Box((0.2, -0.3, 0.1), (0.6, 0.3, 0.6)), grid([0.3], [(0.3, 0.3, 0.2)]), 0.0004)
    e = big.estimate()
    assert e["targets"] == 1000 * 1500 * 1250 and e["candidates"] == 1 and e["pairs"] == e["targets"]
    assert e["core_hours"] == pytest.approx(e["targets"] * SECONDS_PER_TARGET["base"] / 3600)
    with pytest.raises(ValueError, match="1,875,000,000 targets x 1 candidates.*core-hours"):
        big.run(client="process")
    assert big.check_work(math.inf)["core_hours"] > MAX_CORE_HOURS      # a cluster run raises the bound
    four = DesignStudy(BOX, grid([0.3], [(0.3, 0.25, 0.15, 0.1)]), 0.05).estimate()
    assert four["core_hours"] == pytest.approx(3072 * (8e-6 + 0.31e-6 * 24 ** 2) / 3600)
    with pytest.raises(ValueError, match="n_workers"):
        study().run(n_workers=10 ** 6)


@pytest.mark.parametrize("lo, hi, res, match", [
    ((0.2, -0.3, 0.1), (0.6, 0.3, 0.6), 1e-300, "more than 2\\^53"),                    # S1: no chunk list built
    ((-1e308,) * 3, (1e308,) * 3, 0.1, "hi - lo must be finite"),                     # S3: not an OverflowError
    ((0.0, 0.0, 0.0), (1e300, 1e300, 0.0), 1e-300, "more than 2\\^53"),
])
def test_huge_boxes_are_value_errors(lo, hi, res, match):
    with pytest.raises(ValueError, match=match):
        DesignStudy(Box(lo, hi), CANDS, res)


def test_huge_grids_and_workspaces_are_refused_before_they_are_built():
    from redkin.analysis import Workspace
    with pytest.raises(ValueError, match="1 x 1000000 = 1,000,000 candidates"):
        grid([0.3], [(0.3, 0.3, 0.2)] * 10 ** 6)
    with pytest.raises(ValueError, match="more than 10,000"):
        grid([0.3], ((0.3, 0.3, 0.2) for _ in range(10 ** 9)))                         # a generator: not listed
    with pytest.raises(ValueError, match="coarser resolution"):
        Workspace(redkin.powercube("lwa"), 1e-3)


def test_a_stored_row_with_missing_or_mistyped_fields_is_recomputed(tmp_path, reference):
    """S4: a valid JSON row without ``base_height``, or with a string where a number belongs, is computed again."""
    import json
    s = study()
    assert s.run(client="process", store=tmp_path) == reference
    files = sorted(tmp_path.glob("*.json"))
    for f, edit in zip(files, [lambda r: r.pop("base_height"), lambda r: r.update(reachable="0.5"),
                               lambda r: r.update(mean_measure=True)]):
        doc = json.loads(f.read_text())
        edit(doc["row"])
        f.write_text(json.dumps(doc))
    calls = []
    assert s.run(client="process", store=tmp_path, progress=lambda i, n, last: calls.append(i)) == reference
    assert len(calls) > len(CANDS)                              # computed again, not read (one call each)
    assert ResultStore(tmp_path).get(s.key(CANDS[0]), s._stored_columns(CANDS[0]))["base_height"] == 0.3
    files[0].write_text('{"key": "x", "row": ' + "[" * 10000 + "]" * 10000 + "}")    # deep: absent, not a crash
    assert ResultStore(tmp_path).get(files[0].stem) is None


def test_local_cluster_workers_ignore_sigint_and_dask_is_quiet():
    """S2: the default cluster's workers are started with SIGINT ignored (a terminal's Ctrl-C reaches the parent)."""
    import logging

    from redkin.analysis.study import _local_cluster
    handler = signal.getsignal(signal.SIGINT)
    with _local_cluster(1) as cluster, distributed.Client(cluster) as c:
        ignored = c.run(lambda: __import__("signal").getsignal(2) == __import__("signal").SIG_IGN)
        assert list(ignored.values()) == [True]
        assert logging.getLogger("distributed").level >= logging.CRITICAL
        assert signal.getsignal(signal.SIGINT) is handler       # the parent handles Ctrl-C again
