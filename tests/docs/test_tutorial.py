"""The tutorial notebook docs/tutorials/lab.ipynb runs top to bottom and is stored clean."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parents[2] / "docs" / "tutorials" / "lab.ipynb"


@pytest.fixture(scope="module")
def notebook():
    return nbformat.read(NOTEBOOK, as_version=4)


def test_stored_without_outputs(notebook):
    nbformat.validate(notebook)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert code
    assert all(c.outputs == [] and c.execution_count is None for c in code)


@pytest.mark.slow
def test_runs(notebook, tmp_path, monkeypatch):
    # the kernel's figures are shown inline as in Jupyter, not with the suite's Agg backend
    monkeypatch.delenv("MPLBACKEND", raising=False)
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()
    code = [c for c in notebook.cells if c.cell_type == "code"]
    outputs = [o for c in code for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # the planted answers come back: the pattern period of the synthetic stack and the drive
    assert "k = 2 (planted 2)" in text
    assert "Gamma = 11.99" in text or "Gamma = 12.00" in text
    # figures were drawn (stability diagram, mobility maps, comparison)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3
    # nothing was written to stderr (warnings would show up there in the docs)
    assert not [o for o in outputs if o.output_type == "stream" and o.name == "stderr"]
