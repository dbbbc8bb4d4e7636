"""Whether a model continues the run in a results file: the same model (compared as parsed
TOML, so that comments and layout do not count), or the same model with a longer `t_end`,
which extends the run; any other change is named by its first differing key."""

import math
import tomllib

_MISSING = object()


class ResumeError(ValueError):
    """The results file cannot be continued with this model."""


def continuation(stored, model):
    """How `model` continues the run of the model text `stored` (the file's): "same", or
    "extended" when only a dynamic analysis' t_end has grown; ResumeError otherwise."""
    text = model.source or ""
    if stored == text:
        return "same"
    try:
        old, new = _flat(tomllib.loads(stored)), _flat(tomllib.loads(text))
    except tomllib.TOMLDecodeError:
        raise ResumeError("the results file was made by a different model text") from None
    keys = list(new) + [k for k in old if k not in new]
    differ = [k for k in keys if not _equal(old.get(k, _MISSING), new.get(k, _MISSING))]
    if not differ:
        return "same"
    if differ == ["analysis.t_end"] and model.analysis.type == "dynamic" and \
            isinstance(old.get("analysis.t_end"), (int, float)) and \
            new["analysis.t_end"] > old["analysis.t_end"]:
        return "extended"
    key = differ[0]
    raise ResumeError(f"the model differs from the run's in {key} (the run's: "
                      f"{_show(old.get(key, _MISSING))}, now: {_show(new.get(key, _MISSING))}; "
                      "a run is continued by its own model, or extended by a longer [analysis] "
                      "t_end)")


def _flat(table, prefix=""):
    """{dotted key: value} of a parsed TOML document, arrays of tables by their index."""
    out = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out |= _flat(value, f"{path}.")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value, 1):
                out |= _flat(item, f"{path}[{i}].")
        else:
            out[path] = value
    return out


def _equal(a, b):
    """Values as TOML gives them, 10 equal to 10.0 but not to true; NaN equal to NaN (a file's
    'nan' is refused elsewhere)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b and isinstance(a, bool) == isinstance(b, bool)


def _show(value):
    return "not given" if value is _MISSING else repr(value)
