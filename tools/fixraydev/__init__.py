"""Development tooling, not shipped with the package and never imported by the CLI: the
accuracy atlas's writer (atlas.py), the profile x scene matrix that the atlas and
tests/test_profile_bounds.py render (matrix.py), and the performance report (perf.py).
The scripts in tools/ run them; tests find this folder through pytest's pythonpath."""
