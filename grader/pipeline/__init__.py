"""Grading one submission (grading.py), in a time-limited child (sandbox.py, worker.py), and many (batch)."""
