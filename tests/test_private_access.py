"""Nothing outside a class touches its underscored attributes: a walk of the source tree
(``rover_env/``, ``agents/``, ``train/``; not ``tests/``) that fails on every private access
across objects or modules.

A private name is one with a single leading underscore (``_name``, not ``__dunder__``). Counted:

* ``obj._name`` where ``obj`` is anything but ``self`` or ``cls`` (the class's own attributes,
  including those it inherits) or ``super()`` (its base classes' implementation of a hook it
  overrides): another object's state, or a module's private helper through the module's name
  (``module._helper``, whichever module: a project module's helper is used across modules, a
  library's is not its public API);
* ``getattr(obj, "_name")`` (and ``setattr``, ``hasattr``, ``delattr``), the same access
  spelled as a string;
* ``from module import _name``, a module's private name imported into another.

What a class offers to others is a public method or property; :data:`ALLOWED` lists the few
library privates used on purpose, each with its reason.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The source packages walked (tests may reach into what they test).
SOURCE_DIRS = ("rover_env", "agents", "train")

#: Names of a value that is the class's own instance or class.
OWN = frozenset({"self", "cls"})

#: The namedtuple API: public methods and attributes whose leading underscore only keeps them
#: from clashing with field names (Python's documentation of ``collections.namedtuple``).
NAMEDTUPLE_API = frozenset({"_asdict", "_fields", "_field_defaults", "_make", "_replace"})

#: Private names of libraries (standard library, third party) used on purpose, as
#: ``(path relative to the repository, the access as ast.unparse writes it): reason``. Empty:
#: every such use went to a public API (e.g. gymnasium's ``env.np_random``, not
#: ``env._np_random``). An entry needs a reason that no public API does the job.
ALLOWED: dict[tuple[str, str], str] = {}

_ATTRIBUTE_FUNCTIONS = frozenset({"getattr", "setattr", "hasattr", "delattr"})


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _own(node: ast.expr) -> bool:
    """Whether ``node`` is ``self``, ``cls`` or ``super()``."""
    if isinstance(node, ast.Name):
        return node.id in OWN
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id == "super")


def private_accesses(source: str, filename: str = "<source>") -> list[tuple[int, str]]:
    """``(line, access)`` of every private access across objects or modules in ``source``
    (module docstring), in line order; ``access`` as ``ast.unparse`` writes it."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Attribute):
            if _private(node.attr) and node.attr not in NAMEDTUPLE_API and not _own(node.value):
                found.append((node.lineno, ast.unparse(node)))
        elif isinstance(node, ast.Call):
            func, args = node.func, node.args
            if (isinstance(func, ast.Name) and func.id in _ATTRIBUTE_FUNCTIONS
                    and len(args) >= 2 and isinstance(args[1], ast.Constant)
                    and isinstance(args[1].value, str) and _private(args[1].value)
                    and not _own(args[0])):
                found.append((node.lineno, ast.unparse(node)))
        elif isinstance(node, ast.ImportFrom):
            module = "." * node.level + (node.module or "")
            for alias in node.names:
                if _private(alias.name):
                    found.append((node.lineno, f"from {module} import {alias.name}"))
    return sorted(found)


def _source_files() -> list[Path]:
    return sorted(path for d in SOURCE_DIRS for path in (ROOT / d).rglob("*.py")
                  if "__pycache__" not in path.parts)


def test_the_walk_sees_the_packages():
    files = {p.relative_to(ROOT).as_posix() for p in _source_files()}
    assert {"rover_env/sim.py", "rover_env/wheel_contact.py", "agents/candidates.py",
            "rover_env/vector.py", "train/native_vec_env.py"} <= files


def test_no_private_access_across_objects_or_modules():
    found, used = [], set()
    for path in _source_files():
        rel = path.relative_to(ROOT).as_posix()
        for line, access in private_accesses(path.read_text(encoding="utf-8"), str(path)):
            if (rel, access) in ALLOWED:
                used.add((rel, access))
            else:
                found.append(f"{rel}:{line}: {access}")
    assert not found, ("private attributes used outside their class or module (give the "
                       "owner a public method or property):\n" + "\n".join(found))
    assert used == set(ALLOWED), f"allow-list entries no longer needed: {set(ALLOWED) - used}"


@pytest.mark.parametrize("source, expected", [
    ("self._x = 1\ncls._y\nsuper()._on_step()", []),
    ("other._x", [(1, "other._x")]),
    ("sim.contact._slip = s", [(1, "sim.contact._slip")]),
    ("a.b()._c", [(1, "a.b()._c")]),
    ("module._helper(1)", [(1, "module._helper")]),
    ("getattr(env, '_kwargs')\nsetattr(o, '_x', 1)", [(1, "getattr(env, '_kwargs')"),
                                                     (2, "setattr(o, '_x', 1)")]),
    ("getattr(self, '_x', None)\ngetattr(o, 'public')", []),
    ("from .wheel_contact import _N\nfrom rover_env import sim", [(1, "from .wheel_contact "
                                                                    "import _N")]),
    ("t._asdict()\nT._fields\nf._replace(a=1)", []),
    ("o.__class__\no.__dict__", []),
])
def test_what_counts_as_a_private_access(source, expected):
    assert private_accesses(source) == expected
