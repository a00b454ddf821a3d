"""`python -m ttbot` is the `ttbot` command."""

import sys

from ttbot.cli import main

sys.exit(main())
