"""Build of the compiled search (``elvira_pddl.planner._search``); everything else is in pyproject.toml.

The extension is optional: without a C compiler the install still succeeds, and the in-process engine hands
every problem to Fast Downward (``Fallback.UNAVAILABLE``).
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "elvira_pddl.planner._search",
            sources=["elvira_pddl/planner/_search.c"],
            extra_compile_args=["-O3", "-std=c99", "-Wall", "-Wextra", "-Wno-unused-parameter",
                                "-Wno-missing-field-initializers"],
            optional=True,
        )
    ],
)
