"""examples/python_api.ipynb runs top to bottom: its code cells, in order, in one namespace, in a
temporary folder (the .ipynb is read as JSON; no Jupyter needed), and it writes what it says.
Cells tagged `needs-ipython` (inline display) run only where IPython is installed."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
NOTEBOOK = REPO / "examples" / "python_api.ipynb"

def code_cells():
    nb = json.loads(NOTEBOOK.read_text())
    assert nb["nbformat"] == 4
    return [(i, "".join(c["source"]), c.get("metadata", {}).get("tags", []))
            for i, c in enumerate(nb["cells"]) if c["cell_type"] == "code"]


def test_the_notebook_is_valid_and_follows_the_page():
    cells = code_cells()
    for i, src, _ in cells:
        assert not any(line.lstrip().startswith(("%", "!")) for line in src.splitlines()), \
            f"cell {i}: no IPython magics (the test runs the cells as plain Python)"
        compile(src, f"{NOTEBOOK.name}[{i}]", "exec")
    assert all(not c.get("outputs") for c in json.loads(NOTEBOOK.read_text())["cells"]
               if c["cell_type"] == "code"), "the notebook is stored without outputs"
    text = "\n".join(src for _, src, _ in cells)
    for name in ("PhysicsCompiler()", "compile_dsl(source)", "simulate_sph(", "export_particles('dam_break.csv')",
                 "animate_fluid_from_csv(", "save_animation_to_file(", "plot_final_state(", "plot_dam_break(",
                 "plot_energy("):
        assert name in text, f"the notebook does not show {name}"


def test_the_notebook_runs_top_to_bottom(tmp_path, monkeypatch):
    from PIL import Image

    monkeypatch.chdir(tmp_path)
    try:
        import IPython  # noqa: F401
        have_ipython = True
    except ImportError:
        have_ipython = False
    ns = {"__name__": "__main__"}
    for i, src, tags in code_cells():
        if "needs-ipython" in tags and not have_ipython:
            continue
        exec(compile(src, f"{NOTEBOOK.name}[{i}]", "exec"), ns)

    assert ns["result"]["success"]
    solution = ns["solution"]
    n = len(solution.times)
    assert n >= 10
    lines = (tmp_path / "dam_break.csv").read_text().splitlines()
    assert lines[0] == "t,id,x,y,rho"
    assert len(lines) == 1 + n * ns["result"]["n_fluid"]
    for movie in (ns["movie"], ns["movie_speed"]):
        path = Path(movie)
        assert path.is_file() and path.parent.resolve() == tmp_path.resolve()
        if path.suffix == ".gif":
            with Image.open(path) as im:
                assert im.n_frames == n
    for png in ("final_state.png", "dam_break_front.png", "energy.png"):
        assert (tmp_path / png).stat().st_size > 0
    # The physics the plots show: the front runs out, potential energy goes into motion.
    from mechanics_dsl import plots
    m = plots.dam_break_measures(solution)
    assert m["n2"] == pytest.approx(2.0) and m["Z"][-1] > 2.0
    e = plots.energy_measures(solution)
    assert e["kinetic"][-1] > 0 and e["potential"][-1] < e["potential"][0]
    assert np.all(e["mass"] == e["mass"][0])
