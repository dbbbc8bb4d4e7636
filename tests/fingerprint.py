"""Fingerprints of every shipped example's results: each time series at five written steps.

Run ``python tests/fingerprint.py`` to (re)write tests/data/fingerprints.npz; test_examples.py
compares every example run against it, so that a change of the core that changes a result is
seen. Regenerate only for a change that is meant to change results, and say why in the commit.
"""

import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).parent
STORE = HERE / "data" / "fingerprints.npz"


def fingerprint(path):
    """{dataset path: values at five evenly spread written steps} of one results file."""
    out = {}
    with h5py.File(path, "r") as f:
        nt = len(f["time"])
        steps = np.unique(np.linspace(0, nt - 1, 5).round().astype(int))

        def visit(name, obj):
            if (isinstance(obj, h5py.Dataset) and not name.startswith("checkpoint")
                    and obj.maxshape and obj.maxshape[0] is None):
                out[name] = obj[()][steps]

        f.visititems(visit)
    return out


def main():
    from flexsat import load_model, simulate
    from flexsat.cli import main as cli_main  # noqa: F401  (same entry as the tests)

    examples = Path(__file__).resolve().parents[1] / "src" / "flexsat" / "examples"
    store = {}
    with tempfile.TemporaryDirectory() as tmp:
        for toml in sorted(examples.glob("*.toml")):
            name = toml.stem
            out = Path(tmp) / f"{name}.h5"
            simulate(load_model(toml), output=out)
            for key, value in fingerprint(out).items():
                store[f"{name}:{key}"] = value
            print(name, "done", flush=True)
    STORE.parent.mkdir(exist_ok=True)
    np.savez_compressed(STORE, **store)
    print(f"wrote {STORE} ({len(store)} arrays)")


if __name__ == "__main__":
    sys.exit(main())
