"""Where a pip install put the C++ headers and the CMake package, for C++ builds."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def cmake_prefix() -> str:
    """A CMAKE_PREFIX_PATH (';'-separated) under which ``find_package(quadsmc CONFIG)`` finds
    this installation and, when the ``cmeel-eigen`` wheel is installed, Eigen."""
    paths = [str(Path(__file__).resolve().parent)]
    try:
        cmeel = subprocess.run([sys.executable, "-m", "cmeel", "cmake"], capture_output=True, text=True, check=True)
        paths.extend(p for p in cmeel.stdout.strip().split(os.pathsep) if p)
    except (OSError, subprocess.CalledProcessError):
        pass
    return ";".join(paths)
