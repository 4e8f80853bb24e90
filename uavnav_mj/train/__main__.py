"""``python -m uavnav_mj.train``: the training command line."""

import sys

from uavnav_mj.train.trainer import main

sys.exit(main())
