#!/bin/bash
# The message template from the code and the catalogues, and every language's catalogue updated
# from it (babel.cfg).  Run from the repository root with the project's venv.
set -euo pipefail
PYBABEL=${PYBABEL:-.venv/bin/pybabel}
"$PYBABEL" -q extract -F babel.cfg -k N_ -k say -k sayn:1,2 -k operator:2 --no-location --omit-header \
    -o grader/locale/glgrade.pot .
"$PYBABEL" -q update -i grader/locale/glgrade.pot -d grader/locale -D glgrade --no-fuzzy-matching \
    --ignore-obsolete
