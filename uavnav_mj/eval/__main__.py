"""``python -m uavnav_mj.eval``: the benchmark's command line."""

import sys

from uavnav_mj.eval.runner import main

sys.exit(main())
