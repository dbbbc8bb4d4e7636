"""The solver checkpoint in a results file, ``/checkpoint``: the state to resume from.

Two slots ``slot0``, ``slot1``, scalars of a compound type with one member per state array
(``d``, ``v``, ... of the State), written in turns; ``valid`` (2,), the number of
time-series steps each slot's state follows (0: none), and ``time`` (2,), the time of that
step. A writer puts the state into the older slot, flushes, and only then sets its marker
(with `/time`): a kill during the write leaves the other slot valid. Files of earlier versions
hold ``/checkpoint/...`` as time series of states, one per step.
"""

import h5py
import numpy as np

SLOTS = ("checkpoint/slot0", "checkpoint/slot1")


def read_checkpoint(file):
    """The valid solver checkpoint of an open results file: (state, time, steps), `steps` the
    number of time-series steps it follows; None if there is none. Files of earlier versions
    hold one state per step: the last written step's is taken."""
    if "checkpoint" not in file or "time" not in file:
        return None
    group, written = file["checkpoint"], len(file["time"])
    if "valid" in group:  # the slot of the latest step that /time holds (a kill between the
        # two may have written a slot's marker without /time)
        steps, slot = max((int(v), s) if v <= written else (0, s)
                          for s, v in enumerate(group["valid"][()]))
        if steps == 0:
            return None
        record = group[f"slot{slot}"][()]
        return ({key: record[key] for key in record.dtype.names}, float(group["time"][slot]),
                steps)
    if written == 0:  # one state per step
        return None
    state = {}
    group.visititems(lambda name, obj: state.__setitem__(name, obj[written - 1])
                     if isinstance(obj, h5py.Dataset) else None)
    return state, float(file["time"][written - 1]), written


def create_checkpoint(f, steps, time, record):
    """Both checkpoint slots holding the state `record`, slot 0 valid for `steps`."""
    for slot in SLOTS:
        f[slot] = record
    f["checkpoint/valid"] = np.array([steps, 0], dtype=np.int64)
    f["checkpoint/time"] = np.array([time, 0.0])


def state_type(state):
    """The compound type of a checkpoint slot: a member per state array, written in one go."""
    return np.dtype([(key, np.asarray(value).dtype, np.shape(value))
                     for key, value in state.items()])


def fill(record, state):
    """Copy the state into a record of the checkpoint type: the same names, and values that fit
    the types of the first step's."""
    if len(state) != len(record.dtype.names):
        raise ValueError(f"checkpoint: the state holds {sorted(state)}, the first step's "
                         f"{sorted(record.dtype.names)}")
    for key, value in state.items():
        base = record.dtype[key].base
        if np.result_type(value, base) != base:
            raise ValueError(f"checkpoint {key}: {np.asarray(value).dtype} does not fit the "
                             f"{base} of the first step")
        record[key] = value
    return record
