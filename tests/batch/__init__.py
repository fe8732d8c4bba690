"""Batch grading, its database and intake, and the course-platform commands, with real processes."""
