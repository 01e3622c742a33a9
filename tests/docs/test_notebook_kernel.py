"""The notebook pages' kernels start without ipykernel's warning about unencrypted TCP.

``make docs`` executes the user guide and the tutorial with MyST-NB; ``docs/conf.py`` makes
their kernels use IPC transport. Started the way MyST-NB starts them (nbclient, the
``python3`` kernel), a kernel must print nothing on stderr.
"""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

CONF = Path(__file__).resolve().parents[2] / "docs" / "conf.py"


def test_a_kernel_of_the_docs_build_prints_no_tcp_warning(capfd):
    nbclient = pytest.importorskip("nbclient")
    nbformat = pytest.importorskip("nbformat")
    pytest.importorskip("ipykernel")
    from jupyter_client.connect import ConnectionFileMixin

    trait = ConnectionFileMixin.transport
    before = trait.default_value
    try:
        runpy.run_path(str(CONF))  # what Sphinx does with it
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell("print(6 * 7)")]
        client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=60)
        client.execute()
    finally:
        trait.default_value = before
    out, err = capfd.readouterr()
    assert nb.cells[0].outputs[0]["text"] == "42\n"
    assert "TCP without encryption" not in err
    assert "WARNING" not in err, err
