"""``python -m bridgecheck.cli``."""

import sys

from bridgecheck.cli.app import main

sys.exit(main())
