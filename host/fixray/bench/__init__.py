"""`fixray bench`: every profile on every target, timed on the device and scored against the
float64 reference (run.py), its report and plot (report.py, plot.py), and the advice's notes
on the hard cases (notes.py)."""
