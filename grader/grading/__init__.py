"""Grading one submission in this process: the warm session, scene state, wording and pictures."""
