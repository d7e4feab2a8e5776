"""`python -m fxsmc ...`: the fxsmc command, for a Python whose scripts folder is not on
PATH."""
import sys

from fxsmc.cli import main

sys.exit(main())
