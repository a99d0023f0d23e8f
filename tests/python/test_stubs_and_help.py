"""The type stubs name exactly what the module has, and help() explains every public function."""
import ast
import inspect
import os
import unittest

import hallucinate
from hallucinate import _core
from support import needs_build

PACKAGE = os.path.dirname(hallucinate.__file__)


def stub_names(path):
    """{name: set of member names} for classes, and {name: None} for functions / variables."""
    with open(path) as f:
        tree = ast.parse(f.read())
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = None
    return names



@needs_build
class Stubs(unittest.TestCase):
    def test_the_core_stub_lists_every_name_and_member(self):
        stub = stub_names(os.path.join(PACKAGE, "_core.pyi"))
        compiled = {n for n in dir(_core) if not n.startswith("__")}
        self.assertEqual(set(stub) - {"Float32Array"}, compiled)
        for name, members in stub.items():
            if members is None or name == "Float32Array":
                continue
            with self.subTest(cls=name):
                actual = {n for n in dir(getattr(_core, name)) if not n.startswith("__")}
                self.assertEqual(members - {"__init__"}, actual - {"_pybind11_conduit_v1_"})

    def test_the_package_stub_lists_the_python_layer(self):
        stub = stub_names(os.path.join(PACKAGE, "__init__.pyi"))
        ours = {n for n in vars(hallucinate.Hallucinator) if not n.startswith("__")}
        self.assertEqual(stub["Hallucinator"], ours)
        self.assertTrue(os.path.exists(os.path.join(PACKAGE, "py.typed")))

    def test_every_public_callable_has_a_docstring(self):
        things = [hallucinate, hallucinate.load, hallucinate.Model, hallucinate.Hallucinator, hallucinate.Report,
                  hallucinate.Laser, hallucinate.Laser.from_scan]
        things += [getattr(hallucinate.Model, n) for n in ("infer", "hallucinate")]
        things += [getattr(hallucinate.Hallucinator, n) for n in ("process", "process_with_report", "from_scan",
                                                                 "centred", "process_with_belief",
                                                                 "process_with_grid", "lasers")]
        for t in things:
            with self.subTest(thing=getattr(t, "__name__", t)):
                self.assertGreater(len(inspect.getdoc(t) or ""), 20)
        text = "\n".join(inspect.getdoc(t) for t in (hallucinate.load, hallucinate.Model.infer))
        self.assertIn("OSError", text)
        self.assertIn("float32", text)


if __name__ == "__main__":
    unittest.main()
