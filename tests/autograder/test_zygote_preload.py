"""The zygote imports every module of the course library before it forks a kernel, so that no
graded kernel imports one of them itself (the library's packages import their modules lazily)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import rootlocus

LIBRARY = Path(rootlocus.__file__).parent

PRELOADED = """
import json, os, sys
os.environ["OPENBLAS_NUM_THREADS"] = "1"
from rootlocus_grader.sandbox import zygote
before = {name for name in sys.modules if name.startswith("rootlocus.")}
zygote.preload()
print(json.dumps({"before": sorted(before),
                  "after": sorted(name for name in sys.modules if name.startswith("rootlocus."))}))
"""


def test_preloading_imports_every_module_of_the_library_but_the_demo() -> None:
    modules = {".".join(("rootlocus", *path.relative_to(LIBRARY).with_suffix("").parts))
               for path in LIBRARY.rglob("*.py")}
    modules = {name.removesuffix(".__init__") for name in modules} - {"rootlocus", "rootlocus.demo"}
    done = subprocess.run([sys.executable, "-c", PRELOADED], capture_output=True, text=True,
                          timeout=300, check=True)
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert "rootlocus.plot.ticks" not in loaded["before"]     # not imported by importing the grader
    assert modules - set(loaded["after"]) == set()
    assert "rootlocus.plot.locus" in modules and "rootlocus.demo" not in loaded["after"]
