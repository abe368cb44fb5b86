"""The package's surface: every public callable and class has a docstring
that cites only real equation labels of the paper, and the type stubs
(_covgame.pyi) name exactly what the compiled module has."""
import ast
import inspect
import os
import pathlib
import re

import pytest

import covgame
from covgame import _covgame

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUBS = ROOT / "python" / "covgame" / "_covgame.pyi"

# The \label{eq:...} names of the paper (area-coverage-game.tex), without the
# "eq:" prefix; when the paper is at hand the list is checked against it.
PAPER_LABELS = {
    "integrators", "Voronoi", "f", "phij", "phibar", "H", "maxminH", "gradH1", "gradH",
    "up", "gradHs2", "gradHs3", "csj", "us", "gammac", "equilibrium", "CVT", "Hdots1", "H2d",
    "gradH2d1", "2d", "2d fixed point", "gradH2d2", "HessianH", "gradients1", "ds/ds1",
    "dc/ds1", "ds/dp1", "muk", "HessianH2", "detH", "ieq", "Nash condition", "Jacobian1",
    "Jacobian2", "eigenvalues", "trdet", "trJ", "detJ", "mu", "mu2", "mu4", "detJrewrite",
    "hessian",
}
PAPER_CANDIDATES = [pathlib.Path(p) for p in [os.environ.get("COVGAME_PAPER", "")] if p] + [
    ROOT / "paper" / "area-coverage-game.tex",
    ROOT.parent / "shared" / "paper" / "area-coverage-game.tex",
]


def test_label_list_matches_the_paper():
    paper = next((p for p in PAPER_CANDIDATES if p.is_file()), None)
    if paper is None:
        pytest.skip("the paper's LaTeX source is not beside the repository")
    labels = set(re.findall(r"\\label\{eq:([^}]*)\}", paper.read_text()))
    assert labels == PAPER_LABELS


def doc_text(obj) -> str:
    """The docstring without pybind11's leading signature line(s)."""
    doc = inspect.getdoc(obj) or ""
    name = getattr(obj, "__name__", "")
    lines = doc.splitlines()
    # pybind11 writes "name(args) -> ret" first (one line per overload).
    while lines and name and re.match(rf"^(\d+\. )?{re.escape(name)}\(.*\)( -> .*)?$", lines[0]):
        lines.pop(0)
    return "\n".join(lines).strip()


# "(eq. X)", "(eqs. X, Y)", "eq. 'Nash condition'": the first label after
# "eq." (the first two after "eqs.") must be one of the paper's.
CITATION = re.compile(r"\beq(s?)\.\s+((?:'[^']+'|[\w/]+)(?:\s*(?:,|and)\s*(?:'[^']+'|[\w/]+))?)")


def cited_labels(text: str) -> list:
    labels = []
    for plural, group in CITATION.findall(text):
        parts = [p.strip().strip("'") for p in re.split(r"\s*(?:,|\band\b)\s*", group)]
        labels.extend(parts[: 2 if plural else 1])
    return labels


def test_cited_labels_parse():
    assert cited_labels("(eqs. up, us) and (eq. 'Nash condition'), eq. H.") == [
        "up", "us", "Nash condition", "H"]
    assert "Jacobian" not in PAPER_LABELS  # the kind of slip this test is for


def public_members(cls):
    return [name for name in vars(cls) if not name.startswith("_") or name == "__getitem__"]


def compiled_objects():
    for name in dir(_covgame):
        if name.startswith("__"):
            continue
        obj = getattr(_covgame, name)
        if callable(obj):
            yield name, obj
            if inspect.isclass(obj):
                for member in public_members(obj):
                    yield f"{name}.{member}", getattr(obj, member)


def package_objects():
    for name in covgame.__all__:
        obj = getattr(covgame, name)
        if callable(obj):
            yield name, obj
            if inspect.isclass(obj):
                for member in public_members(obj):
                    yield f"{name}.{member}", vars(obj)[member]


@pytest.mark.parametrize("name,obj", list(compiled_objects()) + list(package_objects()),
                         ids=lambda v: v if isinstance(v, str) else "")
def test_every_public_callable_has_a_docstring_with_real_labels(name, obj):
    text = doc_text(obj) if not isinstance(obj, property) else (obj.__doc__ or "")
    assert len(text) >= 10, f"{name} has no docstring"
    for label in cited_labels(text):
        assert label in PAPER_LABELS, f"{name} cites eq. {label!r}, not a label of the paper"


def stub_tree():
    return ast.parse(STUBS.read_text())


def test_stubs_name_what_the_module_has():
    tree = stub_tree()
    stub_names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stub_names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stub_names.add(node.target.id)
    module_names = {n for n in dir(_covgame) if not n.startswith("__")}
    assert stub_names == module_names
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(_covgame, node.name)
        members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        assert members == set(public_members(cls)), node.name


def test_stubs_have_docstrings_with_real_labels():
    for node in ast.walk(stub_tree()):
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            doc = ast.get_docstring(node) or ""
            assert len(doc) >= 10, f"{node.name} has no docstring in the stubs"
            for label in cited_labels(doc):
                assert label in PAPER_LABELS, f"{node.name}: eq. {label!r}"


def test_package_exports_exist():
    for name in covgame.__all__:
        assert hasattr(covgame, name), name
