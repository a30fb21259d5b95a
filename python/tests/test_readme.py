"""The README's "Use it from Python" example runs as shown (in a scratch folder holding the
bundled example and a simulated still log, as its shell lines make)."""

import os
import re
import shutil

from conftest import EXAMPLE, SOURCE_DIR


def test_readme_example_runs(cli, tmp_path, capsys):
    text = (SOURCE_DIR / "README.md").read_text()
    section = text.split("## Use it from Python", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "examples").mkdir()
    shutil.copy(EXAMPLE, tmp_path / "examples")
    cli("simulate-still", "-o", tmp_path / "still.csv", "--hours", "0.05")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    assert "accelerometer" in capsys.readouterr().out
    assert (tmp_path / "calib.yaml").exists()
