"""``seamantic demo``, the main job, as a new user runs it (with short drapes: the scenarios' drape
quality is tested in test_scenarios.py)."""

import json
import subprocess
import sys


def test_demo_builds_validates_classifies_and_orders(tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "seamantic", "demo", "--out", str(out), "--steps", "2"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "SHACL     conforms" in run.stdout
    classes = {g["iri"].split("/id/")[1]: g["classes"]
               for g in json.loads((out / "classification.json").read_text())["garments"]}
    assert classes["skirt/skirt"][0] == "Skirt"
    assert classes["fig7/dress"][0] == "Dress"
    layers = {p["pattern"]: p["layer"] for p in json.loads((out / "layers-fig6.json").read_text())["patterns"]}
    assert layers["shirt/collar"] > layers["pullover/front"] > layers["trousers/left_front"] > layers["shirt/front"]
    assert (out / "seamantic.trig").stat().st_size > 10_000
    for name in ("fig4", "fig5", "fig6", "fig7", "sleeves", "fig8"):
        assert (out / "scenarios" / name / "drape.png").is_file()
    assert (out / "scenarios.png").stat().st_size > 50_000
