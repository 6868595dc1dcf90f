"""Build of the compiled search (``elvira_pddl.planner._search``) and shortest-route trees
(``elvira_pddl._routes``); everything else is in pyproject.toml.

Both extensions are optional: without a C compiler the install still succeeds, the in-process engine hands
every problem to Fast Downward (``Fallback.UNAVAILABLE``) and plan improvement computes its routes in Python.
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
        ),
        Extension(
            "elvira_pddl._routes",
            sources=["elvira_pddl/_routes.c"],
            extra_compile_args=["-O3", "-std=c99", "-Wall", "-Wextra", "-Wno-unused-parameter",
                                "-Wno-missing-field-initializers"],
            optional=True,
        ),
    ],
)
