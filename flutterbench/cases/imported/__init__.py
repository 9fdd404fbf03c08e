"""Models imported from other finite-element programs, and their export.

:mod:`.model` reads the ``[model]`` table of a case file (ANSYS ``.full``,
Matrix Market, Harwell-Boeing, Abaqus matrices, or modal data) into a
:class:`~flutterbench.structure.MatrixSystem` or
:class:`~flutterbench.structure.ModalSystem`; :mod:`.readers` and
:mod:`.ansys` read the files, :mod:`.modal` the modal tables, and
:mod:`.export` writes a case back as files and a ``case.toml`` that imports
them.  See ``docs/importing-models.md``.
"""
