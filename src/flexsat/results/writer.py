"""The results file's writer (docs/results.md): buffered blocks written by one thread, in
HDF5's SWMR mode, crash-consistent, one writer per file, stopping cleanly when the disk is
full."""

import errno
import os
from concurrent.futures import ThreadPoolExecutor
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from time import monotonic

import h5py
import numpy as np

from .checkpoint import HISTORY, SLOTS, create_checkpoint, fill, seal, state_type
from .continuation import ResumeError, continuation
from .hdf5 import (FORMAT, FORMAT_VERSION, check_room, create_constant, create_series,
                   open_results, open_swmr, publish, repack, set_attrs)
from .integrity import rewrite, scan
from .lock import WriterLock
from .settings import settings, write_settings

BUFFER_BYTES = 2**26  # the two blocks in memory (one filled, one written) at most this large


def software_version():
    try:
        return version("flexsat")
    except PackageNotFoundError:
        return "unknown"


class ResultsWriter:
    """Buffered, crash-consistent writer; one :meth:`append` per output step.

    The steps are held in memory and written in blocks (``model.output``): when the steps held
    reach ``block_steps`` or ``flush_seconds`` of wall time have passed since the last write,
    and at :meth:`close`. The first block sets the chunk length along time: the block, or the
    steps the run makes in ``flush_seconds`` if fewer; later blocks end at multiples of it, so
    that a chunk is seldom written twice (in SWMR mode, file space freed by a rewrite is never
    reused). A block writes its time series and the solver state of its last step, into the
    older of two checkpoint slots, and flushes; then `/time` and the slot's marker, and flushes
    again. So a kill at any moment leaves `/time` claiming only steps whose data is there and
    a valid checkpoint (:func:`read_checkpoint`). One writer thread writes the blocks while
    the run fills the next (HDF5 compresses without holding the GIL): at most one block is in
    flight, and :meth:`wait` returns once it is written. The file only changes in HDF5's
    single-writer/multiple-reader (SWMR) mode or as a complete file moved into place, so it
    always opens for reading (``open_results``)."""

    def __init__(self, path, model, mesh, resume=False, due=None):
        self.path = Path(path)
        self.lock = WriterLock(self.path).acquire()  # before the file is touched
        try:
            self._start(model, mesh, resume, due)
        except BaseException:
            self.lock.release()
            raise

    def _start(self, model, mesh, resume, due):
        """Create the file, or (`resume`) rewrite it with its steps up to its checkpoint, the
        output times `due` telling which of its steps are consistent."""
        self.block_steps = model.output.block_steps
        self.flush_seconds = model.output.flush_seconds
        self.rows, self.held = None, 0  # {dataset path: buffer of steps}, the steps held
        self.spare = None  # the buffers of the block being written
        # the one thread that writes the file (HDF5 compresses without the GIL), and its block
        self.thread = ThreadPoolExecutor(max_workers=1, thread_name_prefix="flexsat-writer")
        self.pending = None
        self.records = None  # two solver states (compound records), the latest and a spare
        self.state = None  # (steps, time, record) of the last appended step
        self.arrivals = []  # wall times of the steps appended before the first write
        self.broken = None  # the I/O error after which the file is no longer written
        self.file, self.count, self.chunk, self.slot = None, 0, self.block_steps, 0
        self.last_write = None
        self.resumed = None
        # a state into the checkpoint history every `history_every` output steps
        self.history_every = -(-len(due) // HISTORY) if due is not None else None
        self.history_last = 0  # the steps of the latest history entry
        self.attrs = {"format": FORMAT, "format_version": FORMAT_VERSION,
                      "model": model.source or "", "software_version": software_version(),
                      "status": "running", "message": "", "quaternion_order": "xyzw",
                      "analysis": model.analysis.type,
                      "repositionings": 0}  # every attribute the end writes (hdf5.TEXT_ROOM)
        self.settings = settings(model, mesh)  # /settings: the run's resolved values
        self.static = {f"beams/{name}/reference": mesh.X[nodes.slot_t]
                       for name, nodes in mesh.beams.items()}
        if resume and self._reopen(model, due):
            return
        check_room(self.path, 2**16)
        publish(self.path, self._skeleton)

    def _reopen(self, model, due):
        """Rewrite the file with its consistent steps up to its latest valid checkpoint and
        open it for appending; False if it holds no step to continue from (then the run starts
        afresh). Raises ResumeError if it cannot be continued with this model."""
        try:
            src = open_results(self.path)
        except OSError as exc:
            raise ResumeError(f"cannot open the results file to resume ({exc})") from None
        with src:
            try:
                contents = scan(src, due)
            except OSError as exc:
                raise ResumeError(str(exc)) from None
            if continuation(contents.attrs.get("model", ""), model) == "extended":
                _check_extension(src["time"][()], due, model.analysis)
            # the chunk length the run chose; an earlier layout's file: the block
            chunk = src["time"].chunks[0] if "checkpoint/valid" in src else self.block_steps
        if contents.checkpoint is None:
            if contents.written:
                raise ResumeError(f"no valid checkpoint within its {contents.steps} consistent "
                                  f"steps ({contents.why or 'none written'}): run again with "
                                  "--force")
            return False
        state, time, steps = contents.checkpoint
        self.resumed = state, time
        self.history_last = max((n for n, _, _ in contents.history if n <= steps), default=0)
        check_room(self.path, self.path.stat().st_size, copy=True)
        rewrite(self.path, contents, steps, contents.attrs | {
            "status": "running", "message": "", "model": model.source or ""}, chunk,
                self.settings)
        self.file, self.count, self.chunk = open_swmr(self.path), steps, chunk
        self._open_datasets()
        self.slot = int(np.argmin(self.valid[()]))
        self.last_write = monotonic()
        return True

    def _skeleton(self, f):
        """The root attributes and the datasets without a time axis."""
        set_attrs(f, self.attrs)
        write_settings(f, self.settings)
        for key, value in self.static.items():
            create_constant(f, key, value)

    def _open_datasets(self):
        """Handles of the time series, the checkpoint slots and their marker."""
        self.series = {}
        self.file.visititems(lambda name, obj: self.series.__setitem__(name, obj)
                             if isinstance(obj, h5py.Dataset) and obj.maxshape[:1] == (None,)
                             else None)
        self.slots = [self.file[slot] for slot in SLOTS]
        self.valid, self.times = self.file["checkpoint/valid"], self.file["checkpoint/time"]
        group = self.file["checkpoint"]
        self.sums = group.get("checksum")  # files of an earlier version have none
        self.history = [group.get(name) for name in ("history", "history_time",
                                                      "history_steps")]

    def _allocate(self, record, state):
        """Buffers shaped by the first step: for `block_steps` steps (fewer if they would take
        more than BUFFER_BYTES), and two records of the solver state."""
        values = {key: np.asarray(value) for key, value in record.items()}
        size = sum(value.nbytes for value in values.values())
        self.capacity = max(1, min(self.block_steps, BUFFER_BYTES // max(1, 2 * size)))
        self.rows, self.spare = ({key: np.empty((self.capacity,) + value.shape, value.dtype)
                                  for key, value in values.items()} for _ in range(2))
        dtype = self.slots[0].dtype if self.file else state_type(state)
        self.records = (np.zeros((), dtype), np.zeros((), dtype))
        for record in self.records:  # the names and types are checked once, on the first step
            fill(record, state)
        self.fields = [{key: record[key] for key in dtype.names} for record in self.records]

    def checkpoint(self):
        """The solver state to continue from and the time of its step (``resume``), or None:
        the file held no step, the run starts afresh."""
        return self.resumed

    def append(self, record, state):
        """Add one step: {dataset path: value of that step, "time": t}, and the solver state
        {name: array} at that step (the same names, shapes and types every step). Both are
        copied: the caller may reuse its arrays."""
        now = monotonic()
        if self.rows is None:
            self._allocate(record, state)
            self.last_write = self.last_write or now  # the first step starts the clock
        if self.file is None:
            self.arrivals.append(now)
        if len(record) != len(self.rows):
            raise ValueError(f"results: the step holds {sorted(record)}, the first step "
                             f"{sorted(self.rows)}")
        for key, value in record.items():
            self.rows[key][self.held] = value
        k = int(self.state is not None and self.state[2] is self.records[0])
        spare, fields = self.records[k], self.fields[k]
        if len(state) != len(fields):
            raise ValueError(f"checkpoint: the state holds {sorted(state)}, the first step's "
                             f"{sorted(fields)}")
        for key, value in state.items():
            fields[key][...] = value
        self.held += 1  # an interruption up to here leaves the previous step whole
        self.state = (self.count + self.held, float(record["time"]), spare)
        if self.held == self.capacity or (self.count + self.held) % self.chunk == 0 or \
                now - self.last_write >= self.flush_seconds:
            self._hand_off()

    def _chunk_steps(self):
        """Steps per chunk: `block_steps`, or the steps made in `flush_seconds` at the median
        pace of the steps so far (robust to a slow first step) if fewer; at least one."""
        gaps = np.diff(self.arrivals)
        gap = np.median(gaps) if len(gaps) else np.inf
        per_flush = self.flush_seconds / gap if gap > 0 else np.inf
        return max(1, round(min(self.block_steps, per_flush)))

    def _hand_off(self):
        """Give the steps held, with a copy of their last solver state, to the writer thread
        once it has written the block before, and go on into the other buffers."""
        self.wait()
        if self.file is None:
            self.chunk = self._chunk_steps()
        steps, time, record = self.state
        block = (self.rows, self.count, self.held, (steps, time, record.copy()))
        self.rows, self.spare = self.spare, self.rows
        self.count, self.held = self.count + self.held, 0
        self.last_write = monotonic()
        self.pending = self.thread.submit(self._write, *block)

    def wait(self):
        """Return once the writer thread has written every block given to it; its error, if
        any, is raised here."""
        pending, self.pending = self.pending, None
        if pending is not None:
            pending.result()

    def _create(self, rows, held, state):
        """The file with the first block, every dataset created; then opened in SWMR mode."""

        def build(f):
            self._skeleton(f)
            for key, steps in rows.items():
                create_series(f, key, steps[:held], self.chunk)
            create_checkpoint(f, *state)

        publish(self.path, build)
        self.file, self.slot = open_swmr(self.path), 1
        self._open_datasets()

    def _write(self, rows, start, held, state):
        """In the writer thread, a block of `held` steps from step `start`: the time series
        and the checkpoint's state, a flush, then `/time` and the checkpoint's marker, a flush.
        Until its last line it may be repeated (after an interruption) with the same effect.
        A block that would not fit is not begun (DiskFull); after an error half-way the file is
        left as a kill would leave it (:meth:`_abandon`); either ends the writing."""
        if self.broken is not None:
            raise self.broken
        stop = start + held
        try:
            check_room(self.path, _block_bytes(rows, held, state[2]))
            if self.file is None:
                self._create(rows, held, state)
                return
        except OSError as exc:
            self.broken = exc  # nothing of the block is in the file
            raise
        try:
            steps, time, record = state
            for key in rows:
                if key != "time":
                    self._extend(rows, key, start, stop)
            self.slots[self.slot][()] = record
            self.times[self.slot] = time
            if self.sums is not None:
                self.sums[self.slot] = seal(record, time, steps)
            entry = self._history_due(steps)
            if entry:
                _append(self.history[0], record)
                _append(self.history[1], time)
            self.file.flush()  # the data and the state, before /time and the marker claim them
            self._extend(rows, "time", start, stop)
            self.valid[self.slot] = steps
            if entry:
                _append(self.history[2], steps)
                self.history_last = steps
            self.file.flush()
            self.slot = 1 - self.slot
        except (OSError, RuntimeError) as exc:
            detail = " ".join(str(exc).split())  # one line: HDF5's message has line breaks
            self.broken = OSError(getattr(exc, "errno", None) or errno.EIO,
                                  f"writing the results failed ({detail})", str(self.path))
            self._abandon()
            raise self.broken from None

    def _history_due(self, steps):
        """Whether the block ending at `steps` adds its state to the checkpoint history."""
        return (self.history_every is not None and self.history[2] is not None
                and steps - self.history_last >= self.history_every)

    def _abandon(self):
        """Close the file after HDF5 failed half-way through a write, without letting it write
        more into the file (its handle now points at the null device): the file stays as a
        killed run leaves it, every step that `/time` claims intact (docs/reliability.md)."""
        try:
            null = os.open(os.devnull, os.O_RDWR)
            os.dup2(null, self.file.id.get_vfd_handle())
            os.close(null)
        finally:
            try:
                self.file.close()
            except (OSError, RuntimeError):
                pass
        self.file = False

    def _extend(self, rows, key, start, stop):
        """The block's steps of one time series, by HDF5's own calls (h5py's slicing costs
        more than the write)."""
        rows = rows[key][:stop - start]
        ds = self.series[key].id
        ds.set_extent((stop,) + rows.shape[1:])
        space = ds.get_space()
        space.select_hyperslab((start,) + (0,) * (rows.ndim - 1), rows.shape)
        ds.write(h5py.h5s.create_simple(rows.shape), space, rows)

    def close(self, status, message, build=None, **attrs):
        """Write the steps held; final status and message, and any run statistics as further
        root attributes; `build(file)` adds what the end of an analysis writes (``/modes``).
        After an I/O error the steps held are dropped and the final status is written only if
        there is room; the lock is released in any case."""
        final = {"status": status, "message": message, **attrs}
        try:
            try:
                if self.held and self.broken is None:
                    self._hand_off()
                self.wait()
            except OSError:
                if self.broken is None:
                    raise
            finally:
                self.thread.shutdown()
            self._finish(final, build)
        finally:
            self.lock.release()

    def _finish(self, final, build):
        """The final root attributes (and `build`), into a complete copy of the file
        (attributes written in SWMR mode may be unreadable after a kill), repacked: without the
        chunks that appending wrote anew (a block cut by `flush_seconds` mid-chunk), short
        chunks (a slow start set them) made `block_steps` long."""
        def complete(f):
            with open_results(self.path) as src:
                repack(src, f, self.block_steps)
            set_attrs(f, final)
            if build is not None:
                build(f)

        if self.file is None:  # no step: the skeleton with the final attributes
            self.attrs.update(final)
            publish(self.path, self._skeleton)
            return
        if self.file:
            self.file.close()
        if self.broken is not None and self.file is False:
            return  # left as a killed run leaves it: `flexsat recover` or --resume
        try:
            check_room(self.path, self.path.stat().st_size, copy=True)
            publish(self.path, complete)
        except OSError:
            if self.broken is None:
                raise
            # no room for the status: the file keeps "running"; its steps are all there


def _check_extension(times, due, analysis):
    """A complete run extended by a longer t_end goes on from its last step, which must then
    be an output time of the extended run (else its checkpoint is not a state of that run)."""
    end = times[-1] if len(times) else 0.0
    if not np.any(np.abs(due - end) <= 1e-12 * max(1.0, abs(end))):
        raise ResumeError(f"the run ends at t = {end:g}, which is not an output time of the "
                          f"extended run (every {analysis.output_every} steps of dt = "
                          f"{analysis.dt:g}): it can be extended only from such an end; run "
                          "it again with --force")


def _append(ds, value):
    """One more entry at the end of a resizable dataset."""
    n = ds.shape[0]
    ds.resize((n + 1,))
    ds[n] = value


def _block_bytes(rows, held, record):
    """A bound on the bytes a block adds to the file: its data (compression may add a little),
    the checkpoint state and the growth of each dataset's chunk index."""
    data = sum(rows[key][:held].nbytes for key in rows)
    return int(1.05 * data) + 2 * np.asarray(record).nbytes + 4096 * (len(rows) + 3)
