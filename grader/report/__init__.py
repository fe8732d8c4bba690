"""Reporters: sinks that take a SubmissionResult and write it somewhere; none of them renders.

One module per destination, each registered once in ``sinks`` (the registry the
commands read: a new sink is a module plus one registration); they do not import
each other:

- ``console``      rich terminal report, and the ``glgrade labs`` table
- ``json_report``  the result as strict JSON (schema in docs/result-schema.md)
- ``html``         a self-contained HTML page with the images inline
- ``junit``        JUnit XML for GitLab / GitHub test reports
- ``csv_report``   a gradebook CSV for many submissions
- ``gradescope``   Gradescope's results.json
- ``prairielearn`` PrairieLearn's external-grader results.json
- ``github``       GitHub Actions annotations and job summary

``wording`` holds the phrases they share (figures, diagnosis sentence, error lines).
"""
