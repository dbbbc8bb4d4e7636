"""A failing solve exits 1 with a clear reason and keeps every step computed so far."""

import h5py
import numpy as np

from flexsat.cli import main

from helpers import cantilever


def test_failed_step_keeps_earlier_results(tmp_path, capsys):
    # a gentle ramp to λ = 0.5, then a jump to a load that 8 Newton iterations cannot reach
    text = cantilever(elements=4, steps=4, tip='force = [0.0, 1.0, 0.0]\nhistory = "jump"',
                      extra="[histories.jump]\nt = [0.0, 0.5, 0.75]\nvalue = [0.0, 0.5, 5e4]\n")
    text = text.replace("max_iterations = 40", "max_iterations = 8")
    model = tmp_path / "m.toml"
    model.write_text(text)
    out = tmp_path / "m.h5"
    assert main(["run", str(model), "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "time 0.75" in err and "residual history" in err and "Traceback" not in err
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "failed"
        assert "time 0.75" in f.attrs["message"]
        assert np.allclose(f["time"][()], [0.0, 0.25, 0.5])
        assert f["beams/beam/position"].shape == (3, 5, 3)
