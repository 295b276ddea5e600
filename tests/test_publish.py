"""benchmarks/publish_reproduction.py: the leaf-by-leaf comparison of two
reproductions' numbers and the copy into docs/."""

import importlib.util
import json
from pathlib import Path

BENCH = Path(__file__).parent.parent / "benchmarks"


def _module():
    spec = importlib.util.spec_from_file_location("publish_reproduction", BENCH / "publish_reproduction.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_numbers_are_compared_leaf_by_leaf_timings_apart():
    mod = _module()
    old = {"a": {"x": 1.0, "seconds": 5.0, "rows": [{"v": 2.0}, {"v": float("nan")}]}, "b": [1, 2], "c": "s"}
    new = {"a": {"x": 1.5, "seconds": 7.0, "rows": [{"v": 2.0}, {"v": float("nan")}]}, "b": [1, 2, 3], "d": 1}
    t = mod.compare(old, new)
    # x moved by a third of the larger; the NaN is equal to the NaN; seconds is a timing
    assert t["a"] == {
        "equal": 2,
        "differ": 1,
        "timings": 1,
        "only_one": [],
        "largest": 0.5 / 1.5,
        "at": "/a/x",
    }
    # a list of numbers is one leaf: of another length it differs, with no relative size
    assert t["b"]["differ"] == 1 and t["b"]["largest"] == float("inf")
    assert t["c"]["only_one"] == ["/c"] and t["d"]["only_one"] == ["/d"]


def test_publish_copies_the_run_and_points_the_report_at_its_figures(tmp_path):
    mod = _module()
    out, docs = tmp_path / "out", tmp_path / "docs"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "fig3.png").write_bytes(b"png")
    (out / "report.md").write_text("# r\n\n![Fig. 3](figures/fig3.png)\n")
    (out / "numbers.json").write_text(json.dumps({"a": 1}))
    assert mod.main([str(out), "--docs", str(docs)]) == 0 and not docs.exists()  # compare only
    assert mod.main([str(out), "--docs", str(docs), "--write"]) == 0
    assert (docs / "figures" / "full" / "fig3.png").read_bytes() == b"png"
    assert (docs / "reproduction" / "report.md").read_text() == "# r\n\n![Fig. 3](../figures/full/fig3.png)\n"
    assert json.loads((docs / "reproduction" / "numbers.json").read_text()) == {"a": 1}
    # an unfinished run is said so, not half copied
    (out / "report.md").unlink()
    assert mod.main([str(out), "--docs", str(tmp_path / "other"), "--write"]) == 2
    assert not (tmp_path / "other").exists()
