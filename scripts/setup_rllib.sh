#!/usr/bin/env bash
# A second virtual environment, .venv-rllib, for the RLlib client test (tests/rllib/): RLlib trains PPO on
# uavnav_mj/Train-v0 from the Gymnasium id alone. ray[rllib]==2.60.0 pins gymnasium==1.2.2 while the main
# .venv has a newer Gymnasium, so it cannot live there. Contents: the CPU build of torch first (a plain
# install would pull a multi-GB CUDA build), then the core install of this package (no extras) with
# ray[rllib]==2.60.0 and pytest. Idempotent; scripts/setup.sh must have run first (system packages).
#
#   bash scripts/setup_rllib.sh && .venv-rllib/bin/python -m pytest -q tests/rllib
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
[ -d .venv-rllib ] || "$PY" -m venv .venv-rllib
echo '*' >.venv-rllib/.gitignore  # the environment ignores itself (as Python >= 3.13's venv does)
V=.venv-rllib/bin
"$V/python" -m pip install -q --upgrade pip "setuptools>=69" wheel
# torch first, CPU build: 2.13.0 lies on the project machines' disk; elsewhere take PyTorch's CPU index
"$V/pip" install -q torch==2.13.0 || "$V/pip" install -q torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
"$V/pip" install -q -e . "ray[rllib]==2.60.0" "pytest>=8"
MUJOCO_GL=${MUJOCO_GL:-osmesa} "$V/python" - <<'EOF'
import gymnasium, ray, torch
from ray.rllib.algorithms.ppo import PPOConfig  # noqa: F401

import uavnav_mj

assert "+cpu" in torch.__version__ or not torch.cuda.is_available(), torch.__version__
print("rllib venv: ray", ray.__version__, "| gymnasium", gymnasium.__version__, "| torch", torch.__version__,
      "| uavnav_mj", uavnav_mj.__version__)
EOF
