"""Every notebook runs from its first cell to its last without an error (each notebook's own ``assert`` cells
check what it shows: the paper mission's plan replays with the battery never below zero, the paper cover's 56
linear paths, the 3D paths between connected places).

The notebooks run one after the other in one Jupyter kernel, started once for this module: a kernel's start and
its imports of Drake, unified-planning and matplotlib took about 4.5 s of CPU per notebook when each had a
kernel of its own (nbmake: 38.5 s of CPU for the three, 29.4 s in one kernel, on the loaded 2-core machine).
Before each notebook the kernel forgets every name (``%reset -f``) and closes its figures, so a notebook that
uses a name it does not define itself fails here as in a fresh kernel.
To run one notebook in a fresh kernel: ``pytest --nbmake notebooks/00_quickstart.ipynb`` (nbmake is a dev
dependency).
"""

from __future__ import annotations

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
manager = pytest.importorskip("jupyter_client.manager")

FOLDER = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(FOLDER.glob("*.ipynb"))
FRESH_NAMESPACE = "%reset -f\nimport matplotlib.pyplot\nmatplotlib.pyplot.close('all')\n%reset -f"
"""Run before each notebook: no name left from the one before, no figure open."""


@pytest.fixture(scope="module")
def kernel():
    """One Python kernel in the notebooks' folder (their working directory, as Jupyter gives them)."""
    kernel = manager.KernelManager(kernel_name="python3")
    kernel.start_kernel(cwd=str(FOLDER))
    yield kernel
    kernel.shutdown_kernel(now=True)


def test_the_notebooks_are_found():
    names = {path.name for path in NOTEBOOKS}
    assert {"00_quickstart.ipynb", "01_geometry.ipynb", "02_bezier_vs_misocp.ipynb"} <= names, names


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_the_notebook_runs_to_its_end(kernel, path):
    notebook = nbformat.read(path, as_version=4)
    notebook.cells.insert(0, nbformat.v4.new_code_cell(FRESH_NAMESPACE))
    # raises CellExecutionError (the cell and its traceback) at the first cell that fails
    nbclient.NotebookClient(notebook, km=kernel, timeout=600).execute()
    skipped = [cell.source[:60] for cell in notebook.cells if cell.cell_type == "code" and not cell.execution_count]
    assert not skipped, f"cells that did not run: {skipped}"
