"""The package's layering: stages import only earlier stages, the validator stays independent."""
from __future__ import annotations

import ast
import importlib
import pkgutil
import tomllib

import lts2smv
from repo_paths import ROOT

PACKAGE = ROOT / "lts2smv"

# Pipeline order: a module may import from its own stage and from stages listed before it.
STAGES = ["errors", "pages", "workers", "collector", "sorting", "choices", "naming", "outputs", "plugins", "geometry", "jsonio", "system", "lts_schema", "lts_header", "npzstream", "lts_npz", "lts", "lts_writers",
          "abstraction", "properties", "exporting", "algorithms", "checking", "synthesis", "validating", "pictures", "api", "cli",
          "__main__"]
# Named exceptions to the order, each with its reason.
ALLOWED_UPWARD = {
    ("exporting", "algorithms.observations"),  # export --open outputs exactly the guard atoms' observation table
}
# The independent validator must not reuse the builder's event logic.
FORBIDDEN = {("validating", "abstraction")}


def stage_of(module: str) -> str:
    return module.split(".")[1] if module.count(".") >= 1 else module


def imports_of(path) -> set[str]:
    """Every lts2smv module a file imports, at top level or inside functions."""
    tree = ast.parse(path.read_text(), str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("lts2smv."))
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}: relative import; the package uses absolute imports"
            if node.module and node.module.startswith("lts2smv."):
                found.add(node.module)
    return found


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        yield "lts2smv." + ".".join(parts) if parts else "lts2smv", path


def test_every_module_belongs_to_a_stage():
    unknown = {stage_of(m) for m, _ in modules() if m != "lts2smv"} - set(STAGES)
    assert not unknown, f"modules outside the pipeline order {unknown}: add their stage to STAGES"


def test_imports_follow_the_pipeline():
    bad = []
    for module, path in modules():
        if module == "lts2smv":
            continue
        mine = STAGES.index(stage_of(module))
        for target in imports_of(path):
            theirs = stage_of(target)
            rest = target.split(".", 1)[1]
            if (stage_of(module), theirs) in FORBIDDEN:
                bad.append(f"{module} imports {target} (forbidden)")
            elif STAGES.index(theirs) > mine and (stage_of(module), rest) not in ALLOWED_UPWARD:
                bad.append(f"{module} imports later stage {target}")
    assert not bad, "\n".join(bad)


def test_the_layering_test_catches_a_violation(tmp_path):
    """The checker itself: a validator file importing the builder's events is reported."""
    bad = tmp_path / "x.py"
    bad.write_text("def f():\n    from lts2smv.abstraction.events import compute_events\n")
    assert imports_of(bad) == {"lts2smv.abstraction.events"}
    assert ("validating", stage_of("lts2smv.abstraction.events")) in FORBIDDEN


def test_every_subpackage_is_packaged():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    folders = {".".join(("lts2smv", *p.parent.relative_to(PACKAGE).parts)) for p in PACKAGE.rglob("__init__.py")}
    assert folders <= listed, f"add {sorted(folders - listed)} to [tool.setuptools] packages in pyproject.toml"


def test_api_names_survive_importing_every_module():
    """The verbs export/check/validate are functions, not the stage subpackages, after every import."""
    for info in pkgutil.walk_packages(lts2smv.__path__, "lts2smv."):
        if not info.name.endswith("__main__"):
            importlib.import_module(info.name)
    for name in lts2smv.__all__:
        assert hasattr(lts2smv, name), name
    assert callable(lts2smv.export) and callable(lts2smv.check) and callable(lts2smv.validate)
