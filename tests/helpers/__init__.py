"""Helpers shared by the test modules (import them as ``helpers.<module>``;
``tests/`` is on the path, see ``pyproject.toml``).

- :mod:`helpers.cli`: run the command line and return its one stderr line;
- :mod:`helpers.casefiles`: the example case file, a small frame, a
  Matrix Market model written to a folder, case 1 with scaled sections;
- :mod:`helpers.plots`: close figures after each test, lines by ``gid``;
- :mod:`helpers.shared`: expensive objects (problems, sweeps) built once per
  test session and shared by the modules that use the same one.

Hypothesis strategies are in ``tests/strategies.py``, the property checks in
``tests/property_checks.py``, the hypothesis profiles and the ``deck_file``
fixture in ``tests/conftest.py``.
"""
