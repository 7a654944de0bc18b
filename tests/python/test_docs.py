"""The documentation the product cites is in the repository; the public API has docstrings."""

import importlib
import inspect
import pathlib
import re

from taylorik import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]
MISSING_DESIGN_NOTE = "DESIGN" + ".md"  # split, so this file does not cite it itself


def product_files():
    yield ROOT / "README.md"
    yield from sorted((ROOT / "python" / "taylorik").glob("**/*.py"))
    yield from sorted((ROOT / "tests" / "python").glob("*.py"))
    yield from sorted((ROOT / "docs").glob("*.md"))


def test_no_file_cites_the_design_note_that_is_not_in_the_repository():
    citing = [str(p.relative_to(ROOT)) for p in product_files() if MISSING_DESIGN_NOTE in p.read_text()]
    assert citing == []


def test_every_cited_docs_file_exists():
    cited = {m for p in product_files() for m in re.findall(r"docs/[\w.-]+\.md", p.read_text())}
    assert {"docs/method.md", "docs/experiments.md"} <= cited
    assert [c for c in sorted(cited) if not (ROOT / c).is_file()] == []


# --- Docstrings on the public API -------------------------------------------------------
# Every public class, function, method and property that users reach has a docstring that
# says more than pybind11's bare signature line ("step(self: ..., p: ...) -> ...").

#: Modules whose __all__ is the public API (their submodules in __all__ are walked too).
PUBLIC_MODULES = ("taylorik", "taylorik.objectives", "taylorik.formulas", "taylorik.paths")

# A pybind11 signature line: "name(...) -> type" or, in an overloaded function's list,
# "1. name(...) -> type" (the list starts with the line "Overloaded function.").
_SIGNATURE = re.compile(r"^(\d+\. )?[A-Za-z_]\w*\(.*\)( -> .+)?$")
# The "Members:" list pybind11 appends to an enum's docstring.
_MEMBERS = re.compile(r"(^|\n)Members:\n.*\Z", re.S)


def _described(doc) -> bool:
    """Whether doc says something beyond pybind11's generated signature lines."""
    if not isinstance(doc, str):
        return False
    lines = [line.strip() for line in _MEMBERS.sub("", doc).splitlines()]
    return any(line and line != "Overloaded function." and not _SIGNATURE.match(line) for line in lines)


def _own_classes(cls):
    """cls and its bases, without object and pybind11's base classes."""
    return [k for k in cls.__mro__ if k is not object and k.__module__ != "pybind11_builtins"]


def _members(cls):
    """(qualified name, object) of every public method and property of cls, inherited included.

    Each named after the class that defines it, so that an inherited one is listed once.
    """
    seen = set()
    enum = hasattr(cls, "__members__") and issubclass(type(cls), type)  # a pybind11 enum
    for klass in _own_classes(cls):
        for name, raw in vars(klass).items():
            if name.startswith("_") or name in seen:
                continue
            seen.add(name)
            if enum and name in ("name", "value"):  # pybind11's own enum machinery
                continue
            qualname = f"{_name(klass)}.{name}"
            if isinstance(raw, (staticmethod, classmethod)):
                yield qualname, raw.__func__
            elif isinstance(raw, property) or inspect.isroutine(raw):
                yield qualname, raw


def _name(obj) -> str:
    return f"{obj.__module__}.{obj.__qualname__}"


def _public_api():
    """{qualified name: object} of every public class, function, method and property."""
    out, done = {}, set()

    def walk_module(module, names):
        if module.__name__ in done:
            return
        done.add(module.__name__)
        for name in names:
            obj = getattr(module, name)
            if inspect.ismodule(obj):
                walk_module(obj, getattr(obj, "__all__", ()))
            elif inspect.isclass(obj):
                out[_name(obj)] = obj
                out.update(_members(obj))
            elif inspect.isroutine(obj):
                out[f"{obj.__module__}.{obj.__name__}"] = obj  # (a pybind11 qualname names its record type)

    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        walk_module(module, module.__all__)
    # the compiled module's classes reach users through the package (Stepper.options is a
    # PlanOptions, formulas.get() returns a _core.Formula, ...): all of them
    walk_module(_core, [n for n in dir(_core) if not n.startswith("_")])
    return out


def test_the_public_api_walk_finds_the_bindings():
    api = _public_api()
    for name in (
        "taylorik.planner.Stepper",
        "taylorik._core.Stepper.step",
        "taylorik._core.Stepper.error",
        "taylorik.planner.Formula",
        "taylorik._core.Formula.by_name",
        "taylorik._core.Formula.max_steps",
        "taylorik.objectives.RepetitiveMotion",
        "taylorik._core.RepetitiveMotion.gain",
        "taylorik._core.Obstacles.clearance",
        "taylorik._core.PlanOptions.sigma",
        "taylorik._core.Backend",
        "taylorik._core.plan",
        "taylorik.paths.circle",
        "taylorik.formulas.design",
    ):
        assert name in api
    assert not _described("reset(self: taylorik._core.Stepper, q0: numpy.ndarray) -> None\n")
    assert not _described("Members:\n\n  onepass\n\n  kdl")
    assert _described("reset(self: taylorik._core.Stepper, q0: numpy.ndarray) -> None\n\nStart again.\n")


def _doc(obj):
    doc = obj.__doc__
    if doc is None and isinstance(obj, property) and type(obj) is not property:
        # pybind11's static property (Formula.max_steps) is a property subclass: its doc is
        # kept in property's own slot, which the subclass's __doc__ (None) hides on Python 3.11
        doc = property.__dict__["__doc__"].__get__(obj)
    return doc


def test_every_public_class_method_and_property_has_a_docstring():
    undocumented = sorted(name for name, obj in _public_api().items() if not _described(_doc(obj)))
    assert undocumented == [], f"{len(undocumented)} without a docstring: {undocumented}"
