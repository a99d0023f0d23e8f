"""The README's Python example (the ```python block after <!-- python-example -->) runs and prints."""
import os
import re
import subprocess
import sys
import unittest

from support import SOURCE_DIR, needs_build


def readme_example():
    with open(os.path.join(SOURCE_DIR, "README.md")) as f:
        text = f.read()
    m = re.search(r"<!-- python-example -->\s*```python\n(.*?)```", text, re.S)
    return m.group(1) if m else None


@needs_build
class Readme(unittest.TestCase):
    def test_the_python_example_runs(self):
        code = readme_example()
        self.assertIsNotNone(code, "README.md has no ```python block after <!-- python-example -->")
        self.assertLessEqual(code.count("\n"), 8, "the README promises an 8-line example")
        if not os.path.exists(os.path.join(SOURCE_DIR, "weights", "default.safetensors")):
            self.skipTest("no weights/default.safetensors")
        p = subprocess.run([sys.executable, "-c", code], cwd=SOURCE_DIR, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertRegex(p.stdout, r"^beam 63: laser 4\.00 m, obstacle [0-9.]+ m; 541 beams fused\n$")


if __name__ == "__main__":
    unittest.main()
