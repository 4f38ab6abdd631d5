"""The type stubs name what the compiled module has, member for member, and nothing it does not."""

import ast
import inspect

from conftest import SOURCE
import ergbd._ergbd as module


def stub_names():
    tree = ast.parse((SOURCE / "python" / "ergbd" / "_ergbd.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, members


def test_the_stubs_name_what_the_module_has():
    top, members = stub_names()
    public = {n for n in dir(module) if not n.startswith("__") or n == "__version__"}
    assert top == public
    for name, stubbed in members.items():
        cls = getattr(module, name)
        if issubclass(cls, BaseException):
            continue  # the errors' attributes are set when raised
        has = {n for n, _ in inspect.getmembers(cls) if not n.startswith("_")} | (
            stubbed & {"__init__", "__iter__", "__next__", "__enter__", "__exit__", "__len__"})
        assert stubbed - {"__init__"} == has - {"__init__"}, name
