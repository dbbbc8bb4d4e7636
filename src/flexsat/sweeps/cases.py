"""The cases of a sweep: the full grid of its parameters (dotted key paths of the model file
→ lists of values), each case the base model's TOML document with its values set, checked
by the model reader before anything runs."""

import itertools
import re
import tomllib
from dataclasses import dataclass

from ..errors import ModelError
from ..model import loads_model

_STEP = re.compile(r"^([A-Za-z0-9_-]+)(?:\[(\d+)\])?$")  # a key, or an array of tables' K-th
MAX_CASES = 100_000


@dataclass(frozen=True)
class Case:
    """One case: its number in the grid, its parameter values and its model text."""

    index: int
    values: dict
    text: str

    @property
    def stem(self):
        return f"case-{self.index:04d}"


def grid(parameters, where="parameters"):
    """[{key: value}] of every combination of the parameters, the first key varying slowest;
    ModelError for a parameter that is not a non-empty list."""
    if not isinstance(parameters, dict) or not parameters:
        raise ModelError(where, "must be a table of dotted model keys = [values, ...]")
    for key, values in parameters.items():
        if not isinstance(values, list) or not values:
            raise ModelError(f"{where}.{key!r}", "must be a non-empty list of values")
    total = 1
    for values in parameters.values():
        total *= len(values)
    if total > MAX_CASES:
        raise ModelError(where, f"the grid has {total} cases, more than {MAX_CASES}")
    keys = list(parameters)
    return [dict(zip(keys, combo)) for combo in itertools.product(*parameters.values())]


def set_key(document, path, value, where):
    """Set the dotted key `path` (``sections.boom.EI1``, ``beams[2].elements``: arrays of
    tables counted from 1) in a parsed TOML document, creating missing tables."""
    steps = path.split(".")
    node = document
    for depth, step in enumerate(steps):
        match = _STEP.match(step)
        if match is None:
            raise ModelError(where, "is not a dotted key path (name.name[K].name)")
        name, index = match.group(1), match.group(2)
        last = depth == len(steps) - 1
        if index is None:
            if last:
                node[name] = value
                return
            node = node.setdefault(name, {})
        else:
            tables = node.get(name)
            k = int(index)
            if not isinstance(tables, list) or not 1 <= k <= len(tables):
                count = len(tables) if isinstance(tables, list) else 0
                raise ModelError(where, f"the base model has {count} [[{name}]] tables, no "
                                 f"[{k}]")
            if last:
                raise ModelError(where, f"names a whole [[{name}]] table: name one of its keys")
            node = tables[k - 1]
        if not isinstance(node, dict):
            raise ModelError(where, f"{step!r} is a value in the base model, not a table")


def cases(base_text, parameters, where="parameters"):
    """Every case of the grid with its model text, each checked by the reader: ModelError
    naming the first invalid case, its parameter values and the key the reader refused."""
    import tomli_w

    out = []
    for index, values in enumerate(grid(parameters, where)):
        document = tomllib.loads(base_text)  # a fresh copy
        for key, value in values.items():
            set_key(document, key, value, f"{where}.{key!r}")
        text = tomli_w.dumps(document)
        try:
            loads_model(text)
        except ModelError as exc:
            shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise ModelError(where, f"case {index} ({shown}) is not a valid model: "
                             f"{exc.key}: {exc.message}") from None
        out.append(Case(index, values, text))
    return out
