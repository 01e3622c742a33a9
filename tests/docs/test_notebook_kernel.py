"""The notebook pages' kernels start without ipykernel's warning about unencrypted TCP.

``make docs`` executes the user guide and the tutorial with MyST-NB; ``docs/conf.py`` has
their kernel managers provision CurveZMQ keys. Started the way MyST-NB starts them (nbclient,
the ``python3`` kernel, in the page's folder, not this process's), a kernel must run the cell
and print nothing on stderr.
"""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

CONF = Path(__file__).resolve().parents[2] / "docs" / "conf.py"


def test_a_kernel_of_the_docs_build_prints_no_tcp_warning(capfd, tmp_path):
    nbclient = pytest.importorskip("nbclient")
    nbformat = pytest.importorskip("nbformat")
    pytest.importorskip("ipykernel")
    from jupyter_client.connect import ConnectionFileMixin

    traits = [ConnectionFileMixin.curve_publickey, ConnectionFileMixin.curve_secretkey]
    before = [t.default_value for t in traits]
    page = tmp_path / "page"
    page.mkdir()
    try:
        runpy.run_path(str(CONF))  # what Sphinx does with it
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell("import os; print(os.getcwd())")]
        resources = {"metadata": {"path": str(page)}}  # MyST-NB runs a page in its folder
        client = nbclient.NotebookClient(
            nb, kernel_name="python3", timeout=60, startup_timeout=60, resources=resources
        )
        client.execute()
    finally:
        for trait, value in zip(traits, before, strict=True):
            trait.default_value = value
    out, err = capfd.readouterr()
    assert nb.cells[0].outputs[0]["text"] == f"{page}\n"
    assert list(page.iterdir()) == []  # no socket files left in the page's folder
    assert "TCP without encryption" not in err
    assert "WARNING" not in err, err
