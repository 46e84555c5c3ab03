"""`python -m workbench.cli VERB ...`, as the `workbench` console script."""

import sys

from workbench.cli import main

sys.exit(main())
