"""docs/python.md's walk-through runs, block after block, as a user would paste it into a notebook."""

import os
import re

from conftest import SOURCE


def test_the_walkthrough_runs(tmp_path, capsys):
    text = (SOURCE / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 6
    namespace = {}
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for k, block in enumerate(blocks):
            exec(compile(block, f"docs/python.md block {k + 1}", "exec"), namespace)
    finally:
        os.chdir(cwd)
    for name in ("depth.png", "cloud.ply", "frame/depth.tiff", "sim/recording.raw"):
        assert (tmp_path / name).stat().st_size > 0, name
    printed = capsys.readouterr().out
    assert "events" in printed and "depth RMSE" in printed
