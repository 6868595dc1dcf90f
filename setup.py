"""Build of the compiled search (``elvira_pddl.planner._search``), shortest-route trees (``elvira_pddl._routes``)
and the domain's steps on sets of atoms (``elvira_pddl._steps``); everything else is in pyproject.toml.

The extensions are optional: without a C compiler the install still succeeds, the in-process engine hands
every problem to Fast Downward (``Fallback.UNAVAILABLE``) and plan improvement computes its routes and applies
its steps in Python.
"""

from setuptools import Extension, setup

COMPILE_ARGS = ["-O3", "-std=c99", "-Wall", "-Wextra", "-Wno-unused-parameter", "-Wno-missing-field-initializers"]


def optional_extension(name: str, source: str) -> Extension:
    """A C extension built with ``COMPILE_ARGS`` whose failure to build does not fail the install."""
    return Extension(name, sources=[source], extra_compile_args=COMPILE_ARGS, optional=True)


setup(
    ext_modules=[
        optional_extension("elvira_pddl.planner._search", "elvira_pddl/planner/_search.c"),
        optional_extension("elvira_pddl._routes", "elvira_pddl/_routes.c"),
        optional_extension("elvira_pddl._steps", "elvira_pddl/_steps.c"),
    ],
)
