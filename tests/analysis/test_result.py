"""StudyResult: the table, its files, the Pareto set; the resumable store (issue 15)."""
import csv
import math

import pytest

from redkin.analysis import ResultStore, StudyResult, study_key


def rows():
    base = dict(base_height=0.3, l2=0.3, targets=10, min_measure=0.1, min_manipulability=0.01, dead_share=0.0,
                dead_volume=0.0)
    vals = [("a", 0.2, 0.9, 1.0), ("b", 0.3, 1.0, 0.5), ("c", 0.25, 0.8, 0.8), ("d", 0.35, 0.5, 1.5),
            ("e", 0.4, 0.9, 0.4), ("f", 0.45, math.nan, math.nan)]
    return [dict(name=n, **base, l3=l3, l4=0.2, reachable=r, mean_measure=m) for n, l3, r, m in vals]


def test_table_sorts_and_puts_nan_last():
    res = StudyResult(rows())
    assert [r["name"] for r in res.table(sort="mean_measure")] == ["d", "a", "c", "b", "e", "f"]
    assert [r["name"] for r in res.table(sort="reachable", descending=False)][:2] == ["d", "c"]
    res.table()[0]["name"] = "changed"
    assert res.table()[0]["name"] == "a"                    # copies
    with pytest.raises(ValueError, match="sort"):
        res.table(sort="nope")


def test_pareto_against_brute_force():
    res = StudyResult(rows())
    ok = [r for r in rows() if not math.isnan(r["reachable"])]
    front = {r["name"] for r in ok
             if not any(s["reachable"] >= r["reachable"] and s["mean_measure"] >= r["mean_measure"]
                        and (s["reachable"], s["mean_measure"]) != (r["reachable"], r["mean_measure"]) for s in ok)}
    got = res.pareto(("reachable", "mean_measure"))
    assert {r["name"] for r in got} == front == {"a", "b", "d"}
    assert [r["name"] for r in got] == ["b", "a", "d"]        # best reachable first
    assert {r["name"] for r in res.pareto(("dead_share", "mean_measure"))} == {"d"}   # dead: less is better
    with pytest.raises(ValueError, match="objectives"):
        res.pareto(("name",))


def test_csv_round_trip_and_units(tmp_path):
    res = StudyResult(rows())
    path = res.to_csv(tmp_path / "r.csv")
    with open(path, newline="") as fh:
        data = list(csv.reader(fh))
    assert data[0][:3] == ["name", "base_height (m)", "l2 (m)"] and "mean_measure (rad)" in data[0]
    k = data[0].index("mean_measure (rad)")
    assert [float(r[k]) for r in data[1:6]] == [r["mean_measure"] for r in rows()[:5]]   # full precision
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_parquet_needs_pyarrow(tmp_path):
    try:
        import pyarrow.parquet as pq
    except ImportError:
        with pytest.raises(ImportError, match="pyarrow"):
            StudyResult(rows()).to_parquet(tmp_path / "r.parquet")
        assert not list(tmp_path.iterdir())
        return
    res = StudyResult(rows())
    res.to_parquet(tmp_path / "r.parquet")
    res.to_csv(tmp_path / "r.csv")
    back = pq.read_table(tmp_path / "r.parquet").to_pydict()
    with open(tmp_path / "r.csv", newline="") as fh:
        import csv
        table = list(csv.DictReader(fh))
    assert list(back) == list(table[0])                      # the same columns (with units) as the CSV
    for col, vals in back.items():                           # and the same values, NaN where the CSV is empty
        for v, c in zip(vals, (r[col] for r in table)):
            assert (c == "" and (v is None or (isinstance(v, float) and math.isnan(v)))) or \
                str(v) == c or float(v) == float(c), (col, v, c)


def test_store_round_trip_nan_and_keys(tmp_path):
    s = ResultStore(tmp_path / "s")
    assert s.keys() == [] and s.get("x") is None
    row = rows()[5]
    s.put("k", row)
    back = s.get("k")
    assert back.keys() == row.keys() and math.isnan(back["reachable"]) and back["l3"] == 0.45
    (tmp_path / "s" / "bad.json").write_text("{not json")
    assert s.get("bad") is None                                # a broken file is recomputed, not trusted
    assert study_key({"a": 0.1, "b": [1, 2]}) == study_key({"b": [1, 2], "a": 0.1})
    assert len({study_key({"a": v}) for v in (0.1, 0.1 + 2 ** -55, 0.2)}) == 3
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="file"):
        ResultStore(tmp_path / "f")


def test_equality_is_exact():
    a, b = StudyResult(rows()), StudyResult(rows())
    assert a == b
    r = rows()
    r[0]["mean_measure"] = math.nextafter(r[0]["mean_measure"], 2)
    assert a != StudyResult(r)
