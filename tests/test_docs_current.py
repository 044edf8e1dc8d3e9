"""docs/scene.md is what the scene schema generates (foam_bulk.case.scene_docs)."""

from __future__ import annotations

import difflib

from foam_bulk.case.scene_docs import PAPER_SCENE, REGENERATE, spec_markdown
from foam_bulk.case.schema import REQUIRED, SPEC
from foam_bulk.openfoam import project_root

DOC = project_root() / "docs" / "scene.md"


def test_scene_docs_are_current() -> None:
    want = spec_markdown()
    have = DOC.read_text(encoding="utf-8") if DOC.is_file() else ""
    diff = "".join(list(difflib.unified_diff(have.splitlines(True), want.splitlines(True),
                                             "docs/scene.md", "generated", n=1))[:40])
    assert have == want, f"docs/scene.md is out of date; regenerate it with `{REGENERATE}`:\n{diff}"


def test_every_key_is_documented() -> None:
    text = spec_markdown()
    for section, keys in SPEC.items():
        assert f"### [{section}]" in text
        for name, key in keys.items():
            assert key.doc, f"{section}.{name} has no doc string"
            row = next(line for line in text.splitlines() if line.startswith(f"| `{name}` |")
                       and key.doc.replace("|", "\\|") in line)
            if key.default is REQUIRED:
                assert "**required**" in row
            if key.kind == "float" and key.unit not in ("", "-"):
                assert f"| {key.unit} |" in row, row
    assert (project_root() / PAPER_SCENE).read_text().rstrip() in text
