"""The bench section runs, and our minimiser needs no more terms than berkeley-abc."""

from __future__ import annotations

import shutil

from logicbots.pal.bench import pal_bench


def test_pal_bench_quick():
    result = pal_bench(quick=True)
    assert result["rows"] and result["fit_seconds"] is not None and result["fit_seconds"] > 0
    for row in result["rows"]:
        assert row["ours (best polarity)"] <= row["ours (active high)"]
    if shutil.which("berkeley-abc"):
        assert result["worse_than_abc"] == [], result["worse_than_abc"]
        for f in result["per_function"]:
            assert f["ours_high"] <= f["abc_sop_d"] and f["ours_best"] <= f["abc_sop"], f
