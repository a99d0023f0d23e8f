"""`cmake --install` puts the package where /usr/bin/python3 looks: into a scratch prefix here (the
python component only), imported from outside the build tree; and the default prefix's directory
is on this interpreter's sys.path."""
import os
import subprocess
import sys
import tempfile
import unittest

from support import needs_build

BUILD = os.environ.get("HALLUCINATE_BUILD_DIR", "")
CMAKE = os.environ.get("HALLUCINATE_CMAKE", "cmake")
PREFIX = os.environ.get("HALLUCINATE_INSTALL_PREFIX", "")
SITE = os.environ.get("HALLUCINATE_PYTHON_INSTALL_DIR", "")


@needs_build
@unittest.skipUnless(BUILD and SITE, "run through ctest")
class Install(unittest.TestCase):
    def test_the_configured_directory_is_on_sys_path(self):
        self.assertIn(os.path.join(PREFIX, SITE), sys.path + [p.rstrip("/") for p in sys.path],
                      f"{PREFIX}/{SITE} is not where {sys.executable} looks")

    def test_an_installed_package_imports_and_runs(self):
        with tempfile.TemporaryDirectory() as prefix:
            p = subprocess.run([CMAKE, "--install", BUILD, "--prefix", prefix, "--component", "python"],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            site = os.path.join(prefix, SITE)
            files = sorted(os.listdir(os.path.join(site, "hallucinate")))
            for f in ("__init__.py", "__init__.pyi", "_core.pyi", "bag.py", "py.typed"):
                self.assertIn(f, files)
            self.assertTrue(any(f.startswith("_core") and f.endswith(".so") for f in files), files)
            code = ("import hallucinate, numpy as np; from hallucinate.weights import default_weights; "
                    "print(hallucinate.__file__); m = hallucinate.load(default_weights()); "
                    "print(m.hallucinate(np.full(m.beams, 4.0, np.float32)).shape)")
            env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
            env["PYTHONPATH"] = site
            r = subprocess.run([sys.executable, "-c", code], cwd=prefix, env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            lines = r.stdout.splitlines()
            self.assertTrue(lines[0].startswith(site), lines[0])
            self.assertEqual(lines[1], "(126,)")


if __name__ == "__main__":
    unittest.main()
