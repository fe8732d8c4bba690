"""Click commands with more to them than grader/cli.py's wiring, one module per topic; among them:

- ``batch``      ``batch``, ``export``: a class graded into a folder with a database
- ``platforms``  ``gradescope``, ``prairielearn``: one submission inside a platform's container
- ``render``     ``render``: one scene drawn with the reference shaders to an image file

Each command calls a keyword-only library function (``grader.classroom.batch.run_batch``,
``grader.classroom.platforms.grade_for_platform``); grader/cli.py
registers the commands.
"""
