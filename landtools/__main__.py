"""`python3 -m landtools COMMAND ...`: the same as the installed `landtools` command."""
import sys

from .cli import main

sys.exit(main())
