"""FaultManager.fmu loaded by fmpy inside a Jupyter kernel (ipykernel, driven by jupyter_client):
the kernel's interpreter runs the FMU in its own process, with the kernel's threads around it;
outputs == the replay in this process."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmu_replay  # noqa: E402
from test_fmu_selfcontained import fmu, paper_inputs, reference  # noqa: E402,F401 - shared fixtures


def test_replay_in_a_jupyter_kernel_equals_the_replay_here(fmu, paper_inputs, reference, tmp_path):  # noqa: F811
    jupyter_client = pytest.importorskip("jupyter_client")
    pytest.importorskip("ipykernel")
    out = tmp_path / "kernel.csv"
    km, kc = jupyter_client.manager.start_new_kernel(
        kernel_name="python3", extra_arguments=[], startup_timeout=120, cwd=str(tmp_path)
    )
    try:
        code = (
            f"import sys; sys.path.insert(0, {str(Path(fmu_replay.__file__).parent)!r})\n"
            "import fmu_replay, os\n"
            f"fmu_replay.replay({str(fmu)!r}, {str(paper_inputs[0])!r}, {str(out)!r})\n"
            "print('replayed in', os.getpid())\n"
        )
        reply = kc.execute_interactive(code, timeout=600)
        assert reply["content"]["status"] == "ok", reply["content"]
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    names, rows = fmu_replay.read_outputs(out)
    assert names == reference[0]
    got = np.array([[float(x) for x in r] for r in rows])
    want = np.array([[float(x) for x in r] for r in reference[1]])
    assert np.array_equal(got, want)
