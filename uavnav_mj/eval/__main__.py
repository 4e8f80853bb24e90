"""``python -m uavnav_mj.eval``: the benchmark's command line."""

import sys

from uavnav_mj.eval.cli import main

sys.exit(main())
