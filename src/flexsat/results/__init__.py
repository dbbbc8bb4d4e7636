"""The results file, HDF5 format version 1 (docs/results.md).

The writer holds the output steps in memory and writes them in blocks: every dataset's steps
of the block (compressed, checksummed, chunked along time) and a flush, then `/time` and a
flush, so every step that `/time` claims can be read while the run goes on. ``/`` carries
``status`` = running, complete, failed or interrupted and a ``message``. Additions to the v1
layout: ``/beams/NAME/strain`` (ne, 6) holds the material strains (Γ − Γ0, K − K0) and
``/beams/NAME/stress`` (ne, 6) the material resultants (N, M) of the beam's elements,
``/analysis`` attribute = "static" | "dynamic" | "modal", at the end ``/repositionings``, the
number of re-centrings of the floating frame, and ``/checkpoint``, the solver state to resume
from (:mod:`flexsat.results.checkpoint`); a modal analysis adds ``/modes``, its eigenvalues and
mode shapes about the last written step (:mod:`.modes`). One process writes a file
(:mod:`.lock`); a damaged file is detected (:mod:`.integrity`).
"""

from .hdf5 import FORMAT, FORMAT_VERSION, DamagedResults, DiskFull, open_results
from .integrity import recover
from .lock import LockedError, WriterLock, writer_of
from .reader import Results, UnknownName
from .continuation import ResumeError
from .writer import ResultsWriter

__all__ = ["FORMAT", "FORMAT_VERSION", "DamagedResults", "DiskFull", "LockedError", "Results",
           "ResultsWriter", "ResumeError", "UnknownName", "WriterLock", "open_results", "recover",
           "writer_of"]
