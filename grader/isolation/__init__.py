"""Running untrusted grading in time- and memory-limited child processes: sandbox, worker, executors."""
