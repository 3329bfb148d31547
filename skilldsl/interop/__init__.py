"""Interoperability with the public RoboCup 3D codebases.

- `skilldsl.interop.skl`: UT Austin Villa's .skl skill files and tab-separated parameter files
  (read by `skl_reader`, checked and converted by `skl`, written by `skl_writer`).
- `skilldsl.interop.fcp`: FC Portugal's slot behaviours (XML).
- `skilldsl.interop.export`: our skills written out in either format.

Front-end code: no simulator imports (see docs/interop.md).
"""
