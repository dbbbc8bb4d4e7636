"""The magnified views of the new-user slew (examples/slew-manoeuvre.toml, issue 15): the boom
bending of millimetres made visible beside a 62° slew, and what the VTK export of a long run
costs with and without ``--every``.

Runs the example with dt = 0.01 s and every step written (4001 written steps), then

- ``flexsat export --vtk`` of all steps and with ``--every 40``: file count and total size;
- ``flexsat animate --magnify 200 --every 20``: ``slew-manoeuvre_magnified.gif`` here;
- ``flexsat plot snapshots --relative-to hub --magnify 100``: ``slew-manoeuvre_hub_frame.png``
  here, the booms in the hub's frame;
- ``flexsat export --vtk --magnify 200 --times 0,10,20,30,40`` and a Matplotlib figure drawn from
  those .vtu files (read with meshio): ``slew-manoeuvre_magnified_vtu.png`` here, the
  magnified booms (the points of the .vtu) over the true ones (points − (F − 1) deflection).

Prints the numbers of the gallery page. Usage: ``python docs/figures/make_magnified_slew.py``
(about a minute).
"""

import tempfile
import time
import xml.etree.ElementTree as ET
from importlib.resources import files
from pathlib import Path

import meshio
import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from flexsat import load_model, simulate
from flexsat.cli import main as flexsat

HERE = Path(__file__).resolve().parent
NAME = "slew-manoeuvre"
F = 200.0
TIMES = "0,10,20,30,40"


def _size(directory):
    paths = [p for p in Path(directory).iterdir() if p.is_file()]
    return len(paths), sum(p.stat().st_size for p in paths)


def vtu_figure(directory, out):
    """The booms of the exported steps in (e1, e2): magnified (the .vtu points) and true."""
    entries = [(float(d.get("timestep")), d.get("file")) for d in
               ET.parse(Path(directory) / f"{NAME}.pvd").getroot().iter("DataSet")
               if d.get("part") == "0"]
    fig = Figure(figsize=(7.5, 7.0), layout="constrained")
    ax = fig.add_subplot()
    cmap = colormaps["viridis"]
    largest = 0.0
    for i, (t, name) in enumerate(entries):
        mesh = meshio.read(Path(directory) / name)
        F_file = float(mesh.field_data["magnify"][0])
        drawn = mesh.points
        true = drawn - (F_file - 1.0) * mesh.point_data["deflection"]
        largest = max(largest, np.linalg.norm(mesh.point_data["deflection"], axis=1).max())
        color = cmap(i / max(1, len(entries) - 1))
        for beam in (0, 1):  # the cells' beam index: boom1, boom2
            cells = mesh.cells[0].data[mesh.cell_data["beam"][0] == beam]
            nodes = np.concatenate([cells[:, 0], cells[-1:, 1]])
            ax.plot(*true[nodes, :2].T, color="0.6", lw=1.0, ls=(0, (3, 2)))
            ax.plot(*drawn[nodes, :2].T, color=color, lw=2.0,
                    label=f"t = {t:g} s" if beam == 0 else None)
    ax.plot([], [], color="0.6", lw=1.0, ls=(0, (3, 2)), label="true shape")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("e1 (m)")
    ax.set_ylabel("e2 (m)")
    ax.legend(loc="upper left", fontsize="small", ncols=2)
    ax.set_title(f"{NAME}: the booms of the exported .vtu files (read with meshio)\n"
                 f"export --magnify {F:g}: the deflection from the rigid fit × {F:g}",
                 fontsize="medium")
    fig.savefig(out, dpi=100)
    print(f"largest deflection from the fit in the exported steps {largest * 1e3:.1f} mm, "
          f"drawn {largest * F:.2f} m")


def main():
    model = load_model(files("flexsat") / "examples" / f"{NAME}.toml")
    model.analysis.dt, model.analysis.output_every = 0.01, 1
    with tempfile.TemporaryDirectory() as tmp:
        h5 = Path(tmp) / f"{NAME}.h5"
        start = time.perf_counter()
        simulate(model, output=h5)
        print(f"run: {time.perf_counter() - start:.0f} s, results file "
              f"{h5.stat().st_size / 1e6:.1f} MB")
        for label, extra in (("all steps", []), ("--every 40", ["--every", "40"])):
            out = Path(tmp) / label.replace(" ", "")
            start = time.perf_counter()
            assert flexsat(["export", str(h5), "--vtk", str(out), *extra]) == 0
            count, size = _size(out)
            print(f"export {label}: {count} files, {size / 1e6:.1f} MB, "
                  f"{time.perf_counter() - start:.1f} s")
        gif = HERE / f"{NAME}_magnified.gif"
        assert flexsat(["animate", str(h5), "-o", str(gif), "--magnify", f"{F:g}", "--every",
                        "20", "--dpi", "60", "--fps", "10"]) == 0
        print(f"GIF {gif.stat().st_size / 1e6:.2f} MB")
        hub = HERE / f"{NAME}_hub_frame.png"
        assert flexsat(["plot", str(h5), "snapshots", "--relative-to", "hub", "--magnify",
                        "100", "--times", TIMES, "-o", str(hub)]) == 0
        vtk = Path(tmp) / "magnified"
        assert flexsat(["export", str(h5), "--vtk", str(vtk), "--magnify", f"{F:g}",
                        "--times", TIMES]) == 0
        vtu_figure(vtk, HERE / f"{NAME}_magnified_vtu.png")


if __name__ == "__main__":
    main()
