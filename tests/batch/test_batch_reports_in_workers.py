"""The per-bridge reports are rendered by the pool workers that checked the bridges.

The parent only writes the bytes a worker returns (so the report work is spread over the same
workers as the checks, and a remote Dask worker never needs the output folder). Each worker renders
in a temporary folder of its pool, which is gone when the run ends.
"""

from __future__ import annotations

import os
from pathlib import Path

from bridgecheck.batch.runner import run_batch

from _support.batch_fakes import fake_check, where_render

HEADER = "id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains"


def test_reports_are_rendered_in_the_workers_in_the_pools_temporary_folder(tmp_path: Path) -> None:
    rows = [f"B{k},{12 + k},5e10,6,0.01,ballasted,160,HSLM-A1" for k in range(6)]
    inv = tmp_path / "inv.csv"
    inv.write_text("\n".join([HEADER, *rows]) + "\n")
    s = run_batch(
        inv, tmp_path / "out", check_fn=fake_check, render_fn=where_render, summary_pdf=False
    )
    assert [o.state for o in s.outcomes] == ["checked"] * 6
    seen = {}
    for k in range(6):
        text = (tmp_path / "out" / f"B{k}" / "report.pdf").read_text()
        fields = dict(part.split("=", 1) for part in text.split())
        seen[k] = fields
        assert int(fields["pid"]) != os.getpid()  # not the parent
        assert Path(fields["tmp"]).name.startswith("bridgecheck-pool-")
        assert Path(fields["at"]).parent.parent == Path(fields["tmp"])  # rendered in there
    for fields in seen.values():
        assert not Path(fields["tmp"]).exists()  # removed with the pool
