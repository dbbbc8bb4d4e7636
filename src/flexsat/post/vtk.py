"""VTK export of a results file (``flexsat export RESULTS.h5 --vtk DIR``), for ParaView.

One VTK XML UnstructuredGrid file (``.vtu``) per written step and a ``.pvd`` collection that
lists them with their times (load factors in a static analysis). The files are written by hand:
no VTK library is needed. Data arrays are inline, base64-encoded little-endian binary (the
default) or ASCII.

Each ``.vtu`` holds

- points: the nodes of every beam, beam after beam, each from its ``from`` to its ``to`` end
  (a node that beams share, at a joint or a hinge, appears once in each of them);
- cells: one line (VTK_LINE = 3) per 2-node element;
- point data: ``displacement`` (position − reference), ``velocity``, ``angular_velocity``
  (spatial) and the section triad ``t1``, ``t2``, ``t3`` (the columns of Λ);
- cell data: ``strain`` Γ − Γ0 and ``curvature`` K − K0 (material), the spatial stress
  resultants ``n`` = Λ_mid N and ``m`` = Λ_mid M, the material ones ``N`` and ``M``, and
  ``beam`` (the index of the element's beam, in the file's order).

A dataset the file lacks (an older file without strains) is left out of the export; positions and
rotations are required.

A file with rigid bodies or springs gets, for each step, a second ``.vtu`` of them
(``STEM_bodies_NNNN.vtu``, :class:`_Rig`): each body's centre (a vertex) and a line to each
attached point, moved by the body's recorded position and rotation, with the body's triad as
point data for ParaView's glyphs, and a line per spring between its two points. The ``.pvd``
lists it as part 1 of each step, beside the beams' part 0 (ParaView reads both as one
multiblock dataset).

``every`` or ``times`` export some of the written steps (:func:`selected_steps`); ``magnify``
and ``relative_to`` write the points as the magnified views draw them (:mod:`.magnify`), the
true ``displacement`` kept and the true ``deflection`` from the rigid motion added.

A modal analysis's file gets, besides its steps, one ``.vtu`` per mode and a ``.pvd`` of the
modes (:func:`export_modes`): the base state with the mode shape as point data, for ParaView's
Warp By Vector.
"""

import base64
import re
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ModelError
from ..results.modes import EIGENVALUES
from .bodies import body_series, series_arrays, spring_series
from .data import beam_names, fail, nearest_steps, steps
from .magnify import magnified, rigid_motion
from .modes import base_state, file_modes, shape_scale

VTK_VERTEX, VTK_LINE = 1, 3

_TYPES = {np.dtype("<f8"): "Float64", np.dtype("<i8"): "Int64", np.dtype("u1"): "UInt8"}


def _data_array(name, values, binary, indent="        ", tuples=False):
    """One <DataArray> element: ``values`` (n,) or (n, components)."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        values = values.astype("<f8")
    elif values.dtype == np.uint8:
        pass
    else:
        values = values.astype("<i8")
    components = 1 if values.ndim == 1 else values.shape[1]
    head = (f'{indent}<DataArray type="{_TYPES[values.dtype]}"'
            + (f" Name={quoteattr(name)}" if name else "")
            + (f' NumberOfComponents="{components}"' if components > 1 else "")
            + (f' NumberOfTuples="{len(values)}"' if tuples else ""))
    flat = np.ascontiguousarray(values).ravel()
    if binary:  # inline binary: base64 of (UInt64 byte count, raw bytes)
        raw = flat.tobytes()
        text = base64.b64encode(np.uint64(len(raw)).astype("<u8").tobytes() + raw).decode()
        return f'{head} format="binary">{text}</DataArray>'
    if values.dtype.kind == "f":
        text = " ".join(repr(float(v)) for v in flat)  # repr: the shortest exact decimal
    else:
        text = " ".join(str(int(v)) for v in flat)
    return f'{head} format="ascii">{text}</DataArray>'


def _triads(quaternions):
    """(..., 4) quaternions x, y, z, w -> (..., 3, 3) rotation matrices Λ."""
    shape = quaternions.shape[:-1]
    return Rotation.from_quat(quaternions.reshape(-1, 4)).as_matrix().reshape(shape + (3, 3))


def _midpoint_rotations(quaternions):
    """Λ_mid of every element: the geodesic midpoint of its two nodal rotations,
    Λ_a exp(½ log(Λ_a^T Λ_b)), i.e. scipy's Slerp at ½ (the interpolation by which the mesh
    builds its reference triads at the stiffness point). ``quaternions``: (k, 4) -> (k-1, 3, 3)."""
    a = Rotation.from_quat(quaternions[:-1])
    b = Rotation.from_quat(quaternions[1:])
    half = Rotation.from_rotvec(0.5 * (a.inv() * b).as_rotvec())
    return (a * half).as_matrix()


def _cells(nodes):
    """Connectivity (ne, 2) over beams of ``nodes`` nodes each, and the beam index of each
    element."""
    conn, owner, first = [], [], 0
    for i, k in enumerate(nodes):
        j = np.arange(first, first + k - 1)
        conn.append(np.column_stack([j, j + 1]))
        owner.append(np.full(k - 1, i))
        first += k
    return np.concatenate(conn), np.concatenate(owner)


class _Beams:
    """The datasets of the file's beams, each cut to the steps that every one of them holds."""

    REQUIRED = ("reference", "position", "rotation")
    OPTIONAL = ("velocity", "angular_velocity", "strain", "stress")

    def __init__(self, results):
        file = results.file
        self.names = beam_names(results, "--vtk")
        self.data = {}
        present = {key: True for key in self.OPTIONAL}
        for name in self.names:
            group = file["beams"][name]
            for key in self.REQUIRED:
                if key not in group:
                    fail(results, "--vtk", f"the file has no /beams/{name}/{key}, which the "
                          "VTK export needs")
            for key in self.OPTIONAL:
                present[key] &= key in group
        self.optional = [key for key in self.OPTIONAL if present[key]]
        arrays = {name: {key: file["beams"][name][key][()]
                         for key in self.REQUIRED + tuple(self.optional)}
                  for name in self.names}
        # a running file may be mid-step: take the steps that every dataset holds
        self.steps = steps(results, *(v for a in arrays.values() for key, v in a.items()
                                      if key != "reference"))
        self.arrays = arrays
        self.nodes = [len(arrays[name]["reference"]) for name in self.names]

    def step(self, k, motion=None):
        """Point and cell arrays of written step ``k``; with a :class:`RigidMotion`, the points
        as it draws them and its true ``deflection`` as point data."""
        points, point_data, cell_data = [], {}, {}

        def add(table, key, value):
            table.setdefault(key, []).append(value)

        for name in self.names:
            a = self.arrays[name]
            x, ref = a["position"][k], a["reference"]
            points.append(x if motion is None else motion.draw(ref, x, k))
            add(point_data, "displacement", x - ref)
            if motion is not None:
                add(point_data, "deflection", motion.deflection(ref, x, k))
            for key in ("velocity", "angular_velocity"):
                if key in self.optional:
                    add(point_data, key, a[key][k])
            triad = _triads(a["rotation"][k])  # tI = Λ EI: the columns of Λ
            for i in range(3):
                add(point_data, f"t{i + 1}", triad[:, :, i])
            if "strain" in self.optional:
                add(cell_data, "strain", a["strain"][k][:, :3])
                add(cell_data, "curvature", a["strain"][k][:, 3:])
            if "stress" in self.optional:
                material = a["stress"][k]
                mid = _midpoint_rotations(a["rotation"][k])
                add(cell_data, "n", np.einsum("eij,ej->ei", mid, material[:, :3]))
                add(cell_data, "m", np.einsum("eij,ej->ei", mid, material[:, 3:]))
                add(cell_data, "N", material[:, :3])
                add(cell_data, "M", material[:, 3:])
        join = {key: np.concatenate(v) for key, v in point_data.items()}
        return np.concatenate(points), join, {k_: np.concatenate(v)
                                              for k_, v in cell_data.items()}


class _Rig:
    """The file's rigid bodies and springs as a dataset of their own (``STEM_bodies_NNNN.vtu``):
    points, each body's centre and spoke ends (x_C, x_C + R_C r0, (13.10)) in the file's order,
    then each spring's two ends; cells, a vertex (VTK_VERTEX) at each centre, then a line per
    spoke, then a line per spring; point data the body's triad ``t1``, ``t2``, ``t3`` (the
    columns of R_C, zero at a spring's ends); cell data ``part`` (0 centre, 1 spoke, 2
    spring), ``index`` (of the body or spring in the file's order), ``tension`` and
    ``length`` (a spring's; NaN on a body's cells)."""

    def __init__(self, results, motion=None):
        self.bodies, self.springs = magnified(
            motion, results, [], body_series(results, "position", "--vtk"),
            spring_series(results, "position", "--vtk"))[1:3]
        arrays = series_arrays(self.bodies, self.springs)
        self.steps = steps(results, *arrays) if arrays else len(results.time)
        centres, spokes, ties, first = [], [], [], 0
        for b in self.bodies:
            p = b.ends.shape[1]
            centres.append(first)
            spokes += [(first, first + 1 + j) for j in range(p)]
            first += 1 + p
        ties = [(first + 2 * i, first + 2 * i + 1) for i in range(len(self.springs))]
        self.blocks = [(kind, c) for kind, c in (
            (VTK_VERTEX, np.array(centres, int).reshape(-1, 1)),
            (VTK_LINE, np.array(spokes + ties, int).reshape(-1, 2))) if len(c)]
        spoke_owner = [i for i, b in enumerate(self.bodies) for _ in range(b.ends.shape[1])]
        nb, ns, nt = len(centres), len(spokes), len(ties)
        self.part = np.repeat([0, 1, 2], [nb, ns, nt])
        self.index = np.concatenate([np.arange(nb), spoke_owner, np.arange(nt)]).astype(int)

    def __bool__(self):
        return bool(self.bodies or self.springs)

    def step(self, k):
        """Points, cell blocks, point data and cell data of written step ``k``."""
        points = [np.vstack([b.centre[k], b.ends[k]]) for b in self.bodies]
        points += [s.ends[k] for s in self.springs]
        triads = [np.broadcast_to(_triads(b.rotation[k]), (1 + b.ends.shape[1], 3, 3))
                  for b in self.bodies] + [np.zeros((2, 3, 3))] * len(self.springs)
        triads = np.concatenate(triads) if triads else np.zeros((0, 3, 3))
        point_data = {f"t{i + 1}": triads[:, :, i] for i in range(3)}
        body_cells = np.full(len(self.part) - len(self.springs), np.nan)
        cell_data = {"part": self.part, "index": self.index}
        for key in ("force", "length"):
            cell_data["tension" if key == "force" else key] = np.concatenate(
                [body_cells, [getattr(s, key)[k] for s in self.springs]])
        return np.concatenate(points), self.blocks, point_data, cell_data


def _vtu(points, blocks, point_data, cell_data, fields, binary, vectors="displacement"):
    """The text of one .vtu: ``blocks`` [(VTK cell type, connectivity (m, nodes per cell))]
    its cells in order, ``fields`` {name: number} its field data (``TimeValue``...)."""
    conn = np.concatenate([c.ravel() for _, c in blocks])
    offsets = np.cumsum(np.concatenate([np.full(len(c), c.shape[1]) for _, c in blocks]))
    types = np.concatenate([np.full(len(c), kind, dtype=np.uint8) for kind, c in blocks])
    lines = ['<?xml version="1.0"?>',
             ('<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
              'header_type="UInt64">'),
             "  <UnstructuredGrid>",
             "    <FieldData>"]
    lines += [_data_array(name, np.array([float(v)]), False, "      ", tuples=True)
              for name, v in fields.items()]
    lines += ["    </FieldData>",
              f'    <Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(types)}">',
              f'      <PointData Vectors="{vectors}">']
    lines += [_data_array(name, v, binary) for name, v in point_data.items()]
    lines += ["      </PointData>",
              "      <CellData" + (' Vectors="n"' if "n" in cell_data else "") + ">"]
    lines += [_data_array(name, v, binary) for name, v in cell_data.items()]
    lines += ["      </CellData>", "      <Points>", _data_array("", points, binary),
              "      </Points>", "      <Cells>",
              _data_array("connectivity", conn, binary),
              _data_array("offsets", offsets, binary),
              _data_array("types", types, binary),
              "      </Cells>", "    </Piece>", "  </UnstructuredGrid>", "</VTKFile>", ""]
    return "\n".join(lines)


def _write_series(directory, pvd, files, stale):
    """Write ``files`` ((timestep, part, file name, text) each) and the collection ``pvd``
    listing them into ``directory`` (created if missing), then remove the files of an earlier
    export that match ``stale`` (a regular expression) and the new collection does not list;
    returns (path of the .pvd, number of files of part 0)."""
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelError("--vtk", f"cannot create the directory {directory}: {exc}") from None
    if not directory.is_dir():
        raise ModelError("--vtk", f"{directory} is not a directory")
    entries, names, count = [], set(), 0
    try:
        for timestep, part, name, text in files:
            names.add(name)
            count += part == 0
            (directory / name).write_text(text, encoding="utf-8")
            entries.append(f"    <DataSet timestep={quoteattr(repr(timestep))} group=\"\" "
                           f"part=\"{part}\" file={quoteattr(name)}/>")
        (directory / pvd).write_text("\n".join(
            ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"] + entries + ["  </Collection>", "</VTKFile>", ""]),
            encoding="utf-8")
        for path in directory.iterdir():
            if re.fullmatch(stale, path.name) and path.name not in names and path.is_file():
                path.unlink()
    except OSError as exc:
        raise ModelError("--vtk", f"cannot write into {directory}: {exc}") from None
    return directory / pvd, count


def selected_steps(results, n, every=None, times=None):
    """The written steps exported (of the first ``n``): all, every ``every``-th (the last
    always), or the nearest to each of ``times``; one of the two at most."""
    if every is not None and times is not None:
        fail(results, "--every", "and --times both choose the steps: give one of them")
    if times is not None:
        return nearest_steps(results, times, n)
    if every is None:
        return list(range(n))
    if isinstance(every, bool) or not float(every).is_integer() or every < 1:
        fail(results, "--every", f"{every!r} is not a positive whole number")
    return sorted(set(range(0, n, int(every))) | {n - 1})


def export_vtk(results, directory, ascii=False, stem=None, every=None, times=None,
               magnify=None, relative_to=None):
    """Write one ``.vtu`` per written step of ``results`` (or of those :func:`selected_steps`
    picks by ``every`` or ``times``) and a ``.pvd`` series of them into ``directory`` (created
    if missing); returns (path of the .pvd, number of steps written).

    Files are named ``STEM_NNNN.vtu`` (NNNN the written step) and ``STEM.pvd``, STEM the
    results file's stem unless given; step files of an earlier export of STEM that the new
    series does not list are removed. ``ascii``: ASCII data arrays instead of inline base64
    binary. A file with rigid bodies or springs gets ``STEM_bodies_NNNN.vtu`` beside, part 1 of
    each step in the .pvd (:class:`_Rig`). ``magnify``, ``relative_to``: the points drawn as
    the magnified view draws them (:mod:`.magnify`), the true ``displacement`` kept and the
    true ``deflection`` from the rigid motion added as point data, F as field data
    ``magnify``."""
    motion = rigid_motion(results, "position", "--vtk", magnify, relative_to)
    beams, rig = _Beams(results), _Rig(results, motion)
    stem = stem or Path(str(results.file.filename)).stem
    conn, owner = _cells(beams.nodes)
    n = min(beams.steps, rig.steps, len(motion.centre) if motion else beams.steps)
    width = max(4, len(str(n - 1)))
    fields = {"magnify": motion.factor} if motion else {}
    chosen = selected_steps(results, n, every, times)

    def files():
        for k in chosen:
            points, point_data, cell_data = beams.step(k, motion)
            t = float(results.time[k])
            yield t, 0, f"{stem}_{k:0{width}d}.vtu", _vtu(
                points, [(VTK_LINE, conn)], point_data, cell_data | {"beam": owner},
                {"TimeValue": t} | fields, not ascii)
            if rig:
                yield t, 1, f"{stem}_bodies_{k:0{width}d}.vtu", _vtu(
                    *rig.step(k), {"TimeValue": t} | fields, not ascii, vectors="t1")

    return _write_series(directory, f"{stem}.pvd", files(),
                         re.escape(stem) + r"_(bodies_)?[0-9]{4,}\.vtu")


def export_modes(results, directory, ascii=False, stem=None):
    """Write one ``.vtu`` per mode of a modal analysis's ``results`` and a ``.pvd`` listing them
    (timestep: the mode number) into ``directory``; returns (path of the .pvd, number of modes).

    Files are named ``STEM_mode_NNN.vtu`` (from 1) and ``STEM_modes.pvd``. Each holds the beams
    at the base state (the last written step) with point data ``displacement`` and ``rotation``,
    the real part of the mode's translation and rotation amplitudes, and for a complex mode
    ``displacement_imag`` and ``rotation_imag``; field data ``mode``, ``frequency``, ``omega``,
    ``growth_rate``, ``damping_ratio`` and ``warp_scale``, the factor of ParaView's Warp By
    Vector on ``displacement`` that moves the largest displacement by SHAPE_FRACTION of the
    structure's size. Mode files of an earlier export that the new .pvd does not list are
    removed."""
    found = file_modes(results, "--vtk", "the VTK export of the modes")
    base = base_state(results, "position", "--vtk")
    stem = stem or Path(str(results.file.filename)).stem
    conn, owner = _cells([len(b) for b in base])
    shapes = [found.beam(name).shape for name in results.beams]
    width = max(3, len(str(len(found))))

    def files():
        for i in range(len(found)):
            phi = np.concatenate([s[i] for s in shapes])  # (nodes, 6)
            data = {"displacement": phi[:, :3].real, "rotation": phi[:, 3:].real}
            if np.iscomplexobj(phi):
                data |= {"displacement_imag": phi[:, :3].imag, "rotation_imag": phi[:, 3:].imag}
            fields = {"TimeValue": i + 1, "mode": i + 1} | {
                key: getattr(found, key)[i] for key in EIGENVALUES} | {
                "warp_scale": shape_scale(base, [phi[:, :3].real])}
            yield i + 1, 0, f"{stem}_mode_{i + 1:0{width}d}.vtu", _vtu(
                np.concatenate(base), [(VTK_LINE, conn)], data, {"beam": owner}, fields,
                not ascii)

    return _write_series(directory, f"{stem}_modes.pvd", files(),
                         re.escape(stem) + r"_mode_[0-9]{3,}\.vtu")
