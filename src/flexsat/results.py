"""Results file, HDF5 format version 1 (MODEL_FORMAT.md §3): writer and reader.

The writer appends each output step to resizable datasets and flushes the file, so that every
complete step can be read while the run goes on. ``/`` carries ``status`` = running, complete or
failed and a ``message``. Additions to the v1 layout: ``/beams/NAME/strain`` (ne, 6) holds the
material strains (Γ − Γ0, K − K0) and ``/beams/NAME/stress`` (ne, 6) the material resultants
(N, M) of the beam's elements, ``/analysis`` attribute = "static" | "dynamic", and at the end
``/repositionings``, the number of re-centrings of the floating frame.
"""

from importlib.metadata import PackageNotFoundError, version

import h5py
import numpy as np

FORMAT = "flexsat-results"
FORMAT_VERSION = 1


def software_version():
    try:
        return version("flexsat")
    except PackageNotFoundError:
        return "unknown"


class ResultsWriter:
    """Append-only writer; one :meth:`append` per output step."""

    def __init__(self, path, model, mesh):
        self.file = h5py.File(path, "w")
        attrs = self.file.attrs
        attrs["format"] = FORMAT
        attrs["format_version"] = FORMAT_VERSION
        attrs["model"] = model.source or ""
        attrs["software_version"] = software_version()
        attrs["status"] = "running"
        attrs["message"] = ""
        attrs["quaternion_order"] = "xyzw"
        attrs["analysis"] = model.analysis.type
        for name, nodes in mesh.beams.items():
            self.file[f"beams/{name}/reference"] = mesh.X[nodes.slot_t]
        self.count = 0
        self.file.flush()

    def append(self, record):
        """Add one step: {dataset path: value of that step}."""
        for key, value in record.items():
            value = np.asarray(value)
            if key not in self.file:
                chunk = (max(1, min(64, 2**16 // max(1, value.size))),) + value.shape
                self.file.create_dataset(key, shape=(0,) + value.shape, dtype=value.dtype,
                                         maxshape=(None,) + value.shape, chunks=chunk)
            ds = self.file[key]
            ds.resize(self.count + 1, axis=0)
            ds[self.count] = value
        self.count += 1
        self.file.flush()

    def close(self, status, message, **attrs):
        """Final status and message, and any run statistics as further root attributes."""
        self.file.attrs["status"] = status
        self.file.attrs["message"] = message
        for key, value in attrs.items():
            self.file.attrs[key] = value
        self.file.close()


class _Group:
    def __init__(self, group):
        self._g = group

    def __getattr__(self, name):
        try:
            return self._g[name][()]
        except KeyError:
            raise AttributeError(name) from None


class Results:
    """Read a results file: ``Results(path).beam("AB").position`` etc. (NumPy arrays)."""

    def __init__(self, path):
        self.file = h5py.File(path, "r")
        if self.file.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a flexsat results file")
        self.attrs = dict(self.file.attrs)
        self.time = self.file["time"][()]

    def beam(self, name):
        return _Group(self.file["beams"][name])

    def point(self, name):
        return _Group(self.file["points"][name])

    @property
    def beams(self):
        return list(self.file["beams"])

    @property
    def energy(self):
        return {k: v[()] for k, v in self.file["energy"].items()}

    @property
    def solver(self):
        return {k: v[()] for k, v in self.file["solver"].items()}

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
