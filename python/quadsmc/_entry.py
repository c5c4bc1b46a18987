"""A study module that is also its entry point.

``quadsmc.robust(...)``, ``quadsmc.tune(...)`` and ``quadsmc.pareto(...)`` run a whole study and
return its result object, while ``quadsmc.robust.verdict``, ``quadsmc.tune.VARIANTS`` and the
other pieces stay where a study's code already imports them from: the module's class is swapped
for one whose call is the study's entry point, so one name serves both uses."""

import inspect
import sys
import types
from typing import Callable


def make_callable(module_name: str, entry: Callable) -> None:
    """Calling the module ``module_name`` calls ``entry`` (its signature and docstring shown by help())."""

    class StudyModule(types.ModuleType):
        def __call__(self, *args, **kwargs):
            return entry(*args, **kwargs)

    StudyModule.__call__.__doc__ = entry.__doc__
    module = sys.modules[module_name]
    module.__class__ = StudyModule
    module.__signature__ = inspect.signature(entry)  # what help() and inspect show for quadsmc.robust(...)
