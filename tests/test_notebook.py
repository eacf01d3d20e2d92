"""The tour notebook (examples/tour.ipynb) is stored without outputs and runs from top to bottom."""

from __future__ import annotations

import nbformat
from nbclient import NotebookClient

from .conftest import ROOT

TOUR = ROOT / "examples" / "tour.ipynb"


def test_the_tour_is_stored_without_outputs():
    nb = nbformat.read(TOUR, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


def test_the_tour_runs_and_shows_the_chapters_figures(tmp_path):
    nb = nbformat.read(TOUR, as_version=4)
    NotebookClient(nb, timeout=180, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 2  # figure 8.7's joint patterns and the lattice
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("som-jacobian" in h and "<table>" in h for h in html)  # a result shows itself as a table
    assert not list(tmp_path.glob("runs")), "the tour saves nothing"
