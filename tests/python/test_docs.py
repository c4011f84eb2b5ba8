"""docs/python.md's examples, run in order in one namespace from the repository's root."""
import os
import re
import shutil

from conftest import MOCAP, SOURCE_DIR, require


def test_the_examples_of_docs_python_md_run(capsys):
    require(MOCAP / "hug_mp" / "csv" / "S01_trajs.csv")
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 4
    cwd = os.getcwd()
    os.chdir(SOURCE_DIR)
    try:
        # As a user in a fresh clone: the examples' output folder does not exist yet.
        shutil.rmtree("out/python_docs", ignore_errors=True)
        # The shared captures may live elsewhere (SYNERGY_MOCAP_DIR).
        namespace: dict = {}
        for block in blocks:
            block = block.replace("../shared/mocap", str(MOCAP))
            exec(compile(block, "docs/python.md", "exec"), namespace)
        assert os.path.getsize("out/python_docs/speed_profiles.png") > 1000
        out = capsys.readouterr().out
        assert "SC/JT:" in out and "LateSC:" in out
        assert out.rstrip().endswith("True")  # the Python model's run replays bit-identically
    finally:
        namespace.clear()
        import synergy
        synergy.unregister_model("LateSC")
        os.chdir(cwd)
